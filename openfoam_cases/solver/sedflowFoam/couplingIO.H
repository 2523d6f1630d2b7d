/*---------------------------------------------------------------------------*\
    sedflowFoam coupling I/O with the Python driver.

    Binary files (little-endian): int64 magic, int64 ncells, then contiguous
    float64 arrays in global OpenFOAM cell order, vectors as x,y,z per cell.
    Control lines go through two FIFOs created by Python. In parallel only the
    master rank touches files/FIFOs; cell arrays are gathered/scattered in
    global cell order using processorN/constant/polyMesh/cellProcAddressing.
\*---------------------------------------------------------------------------*/

#ifndef sedflowCouplingIO_H
#define sedflowCouplingIO_H

#include "fvCFD.H"
#include "labelIOList.H"
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <vector>

namespace sedflow
{

using namespace Foam;

static const std::int64_t MAGIC = 0x5345444657;  // "SEDFW"

static_assert(sizeof(double) == 8, "float64 required");

class CouplingIO
{
    const fvMesh& mesh_;
    const fileName dir_;

    //- Local cell -> global cell (identity in serial)
    labelList addr_;

    //- Global number of cells
    label nGlobal_;

    //- Per-rank addressing, master only (parallel)
    List<labelList> procAddr_;

    std::ifstream in_;
    std::ofstream out_;

public:

    CouplingIO(const fvMesh& mesh, const fileName& dir)
    :
        mesh_(mesh),
        dir_(dir),
        addr_(identity(mesh.nCells())),
        nGlobal_(mesh.nCells())
    {
        if (Pstream::parRun())
        {
            labelIOList cpa
            (
                IOobject
                (
                    "cellProcAddressing",
                    mesh.facesInstance(),
                    polyMesh::meshSubDir,
                    mesh,
                    IOobject::MUST_READ,
                    IOobject::NO_WRITE,
                    false
                )
            );
            addr_ = cpa;
            procAddr_.setSize(Pstream::nProcs());
            procAddr_[Pstream::myProcNo()] = addr_;
            Pstream::gatherList(procAddr_);
            nGlobal_ = returnReduce(mesh.nCells(), sumOp<label>());
        }

        if (Pstream::master())
        {
            // Python holds both FIFOs open read-write, so these never block.
            out_.open(dir_/"foam2py.fifo", std::ios::out);
            in_.open(dir_/"py2foam.fifo", std::ios::in);
            if (!out_.good() || !in_.good())
            {
                FatalErrorInFunction
                    << "Cannot open FIFOs in " << dir_ << nl
                    << "    (the Python driver must create py2foam.fifo"
                    << " and foam2py.fifo first)" << exit(FatalError);
            }
        }
    }

    label nGlobal() const { return nGlobal_; }

    //- Send one control line (master only); false if the pipe is broken
    bool sendLine(const std::string& line)
    {
        if (!Pstream::master()) return true;
        out_ << line << '\n';
        out_.flush();
        return out_.good();
    }

    //- Read one control line; same result on all ranks. false on EOF.
    bool readLine(std::string& line)
    {
        label ok = 1;
        Foam::string s;
        if (Pstream::master())
        {
            if (!std::getline(in_, line)) { ok = 0; line.clear(); }
            s = line;
        }
        Pstream::scatter(ok);
        Pstream::scatter(s);
        line = s;
        return ok;
    }

    //- Append a local cell field (nComp doubles per cell) to a global
    //  buffer (master) in global cell order.
    void gather
    (
        const UList<scalar>& local, label nComp, std::vector<double>& buf
    ) const
    {
        const label off = buf.size();
        if (Pstream::master()) buf.resize(off + nComp*nGlobal_);

        if (!Pstream::parRun())
        {
            std::copy(local.begin(), local.end(), buf.begin() + off);
            return;
        }

        List<scalarField> all(Pstream::nProcs());
        all[Pstream::myProcNo()] = scalarField(local);
        Pstream::gatherList(all);
        if (Pstream::master())
        {
            forAll(all, proci)
            {
                const labelList& a = procAddr_[proci];
                forAll(a, i)
                {
                    for (label c = 0; c < nComp; ++c)
                    {
                        buf[off + nComp*a[i] + c] = all[proci][nComp*i + c];
                    }
                }
            }
        }
    }

    //- Take a global array (master, at global offset off) and give each
    //  rank its local cells.
    void scatter
    (
        const std::vector<double>& buf, label off, label nComp,
        UList<scalar> local   // a view: filled in place
    ) const
    {
        if (!Pstream::parRun())
        {
            std::copy
            (
                buf.begin() + off, buf.begin() + off + nComp*nGlobal_,
                local.begin()
            );
            return;
        }

        if (Pstream::master())
        {
            for (label proci = 0; proci < Pstream::nProcs(); ++proci)
            {
                const labelList& a = procAddr_[proci];
                scalarField f(nComp*a.size());
                forAll(a, i)
                {
                    for (label c = 0; c < nComp; ++c)
                    {
                        f[nComp*i + c] = buf[off + nComp*a[i] + c];
                    }
                }
                if (proci == Pstream::masterNo())
                {
                    std::copy(f.begin(), f.end(), local.begin());
                }
                else
                {
                    OPstream toProc(Pstream::commsTypes::scheduled, proci);
                    toProc << f;
                }
            }
        }
        else
        {
            IPstream fromMaster
            (
                Pstream::commsTypes::scheduled, Pstream::masterNo()
            );
            scalarField f(fromMaster);
            std::copy(f.begin(), f.end(), local.begin());
        }
    }

    //- Write header + buffer atomically (temp file + rename), master only
    void writeFile(const word& name, const std::vector<double>& buf) const
    {
        if (!Pstream::master()) return;
        const std::string target = dir_/name;
        const std::string tmp = target + ".tmp";
        {
            std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
            const std::int64_t hdr[2] = {MAGIC, std::int64_t(nGlobal_)};
            os.write(reinterpret_cast<const char*>(hdr), sizeof(hdr));
            os.write
            (
                reinterpret_cast<const char*>(buf.data()),
                buf.size()*sizeof(double)
            );
            if (!os.good())
            {
                FatalErrorInFunction
                    << "Failed writing " << tmp << exit(FatalError);
            }
        }
        if (std::rename(tmp.c_str(), target.c_str()) != 0)
        {
            FatalErrorInFunction
                << "Cannot rename " << tmp << " to " << target
                << exit(FatalError);
        }
    }

    //- Read a file with nPerCell doubles per cell (master only)
    void readFile
    (
        const word& name, label nPerCell, std::vector<double>& buf
    ) const
    {
        if (!Pstream::master()) return;
        const std::string fn = dir_/name;
        std::ifstream is(fn, std::ios::binary);
        std::int64_t hdr[2] = {0, 0};
        is.read(reinterpret_cast<char*>(hdr), sizeof(hdr));
        if (!is.good() || hdr[0] != MAGIC || hdr[1] != nGlobal_)
        {
            FatalErrorInFunction
                << "Bad header in " << fn << ": magic " << label(hdr[0])
                << " ncells " << label(hdr[1]) << " (expected "
                << nGlobal_ << " cells)" << exit(FatalError);
        }
        buf.resize(nPerCell*nGlobal_);
        is.read
        (
            reinterpret_cast<char*>(buf.data()), buf.size()*sizeof(double)
        );
        if (!is.good())
        {
            FatalErrorInFunction
                << "Short file " << fn << exit(FatalError);
        }
    }
};


//- View of a vector field as flat doubles (x,y,z per cell)
inline UList<scalar> flat(vectorField& f)
{
    return UList<scalar>(reinterpret_cast<scalar*>(f.data()), 3*f.size());
}

inline const UList<scalar> flat(const vectorField& f)
{
    return UList<scalar>
    (
        const_cast<scalar*>(reinterpret_cast<const scalar*>(f.cdata())),
        3*f.size()
    );
}

} // End namespace sedflow

#endif
