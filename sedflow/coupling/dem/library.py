"""LIGGGHTS in-process through ctypes on Debian's libliggghts.so (serial only).

Forces: LIGGGHTS' own CFD-coupling force fix, ``fix couple/cfd/force/implicit``, adds
Ksl (uf - v) + dragforce to each atom at every step from three per-atom arrays, which
Python writes in place through the pointers from lammps_extract_fix (Ksl = K, uf = 0,
dragforce = a: the same F = a - K v as the files transport's `fix addforce` of
atom-style variables, at an eighth of its cost: the variables took a quarter of
LIGGGHTS' time in a settled Case 1 bed). It needs a `fix couple/cfd`, here with
``couple_every 0`` (no exchange of its own). State: lammps_extract_atom arrays copied
into numpy.

Errors: LIGGGHTS 3.8's Error::all() ends with MPI_Finalize(); exit(1), which ends
this whole process. So the coupled run executes in a child process that its parent
supervises (sedflow.coupling.supervisor.run_case): the parent reports the ERROR line of the
LIGGGHTS log. A LIGGGHTS call that does not return within `timeout` is ended the same
way, by a watchdog thread that reports and exits (a call inside C cannot be interrupted).

On N MPI ranks (`dem.ranks`, the coupling child started under mpirun): every rank opens
LIGGGHTS on the communicator, rank 0 runs the coupling loop and each call of this class
there is broadcast first, so all ranks make the same LIGGGHTS calls (`serve` is the
loop of the other ranks). Each rank holds only its local atoms: state() gathers them on
rank 0 and sorts by id, set_forces() broadcasts the forces and every rank takes its own
by id.
"""

from __future__ import annotations

import ctypes
import os
import time
from contextlib import contextmanager

import numpy as np

from sedflow.coupling.failure import Watchdog
from sedflow.mpi import leave_mpi_job, mark_own_mpi_vars, mpirun

from .base import DEMTransport, ParticleState, id_order, sorted_state

# F = Ksl (uf - v) + dragforce on every atom at every step (post_force), as fix addforce
FORCE_FIX = "fix sedflow_force all couple/cfd/force/implicit"

_LIB = None
c_dp = ctypes.POINTER(ctypes.c_double)


def _load() -> ctypes.CDLL:
    global _LIB
    if _LIB is None:
        # A singleton MPI start would fork an `orted` daemon that inherits (and keeps)
        # every open file of this process, e.g. the HDF5 record with its lock.
        os.environ.setdefault("OMPI_MCA_ess_singleton_isolated", "1")
        # libliggghts.so needs MPI symbols in the global namespace
        ctypes.CDLL("libmpi.so.40", mode=ctypes.RTLD_GLOBAL)
        lib = ctypes.CDLL("libliggghts.so", mode=ctypes.RTLD_GLOBAL)
        vp, cp = ctypes.c_void_p, ctypes.c_char_p
        lib.lammps_open_no_mpi.argtypes = [ctypes.c_int, ctypes.POINTER(cp), ctypes.POINTER(vp)]
        lib.lammps_open_no_mpi.restype = None
        lib.lammps_open.argtypes = [ctypes.c_int, ctypes.POINTER(cp), vp, ctypes.POINTER(vp)]
        lib.lammps_open.restype = None
        lib.lammps_close.argtypes = [vp]
        lib.lammps_file.argtypes = [vp, cp]
        lib.lammps_command.argtypes = [vp, cp]
        lib.lammps_command.restype = cp
        lib.lammps_extract_global.argtypes = [vp, cp]
        lib.lammps_extract_global.restype = vp
        lib.lammps_extract_atom.argtypes = [vp, cp]
        lib.lammps_extract_atom.restype = vp
        lib.lammps_extract_fix.argtypes = [vp, cp] + [ctypes.c_int] * 4
        lib.lammps_extract_fix.restype = vp
        _LIB = lib
    return _LIB


class LibraryTransport(DEMTransport):
    name = "library"

    def __init__(self, input_script, workdir, log_path, timeout=600.0, steps_per_exchange=20,
                 setup_each_advance=False, comm=None):
        super().__init__(input_script, workdir, log_path, timeout, steps_per_exchange, setup_each_advance)
        self._lib = _load()
        self._h = None
        self.comm = comm if comm is not None and comm.size > 1 else None   # mpi4py communicator
        self._rows = None        # (ids given to set_forces, local ids, row of each local atom)
        self._order = None       # (gathered ids, the permutation that sorts them)
        self._watchdog = Watchdog(timeout)
        if self.comm is not None and self.comm.rank == 0:     # `serve` builds its own from these
            self.comm.bcast((input_script, workdir, log_path, timeout, steps_per_exchange,
                             setup_each_advance), root=0)

    @classmethod
    def launch(cls, cmd, env, ranks):
        """On N ranks the coupling process itself runs under mpirun: rank 0 runs the loop
        (libliggghts on the communicator), the others serve; the ranks die with mpirun,
        mpirun with the supervisor."""
        if ranks == 1:
            return cmd, env
        return [*mpirun(ranks, "--bind-to", "none"), *cmd], mark_own_mpi_vars(env)

    @classmethod
    def bootstrap(cls, ranks):
        if ranks == 1:
            return {}
        from mpi4py import MPI
        from sedflow.coupling.failure import die_with_parent
        comm = MPI.COMM_WORLD
        die_with_parent()                           # with mpirun, whatever kills it
        if comm.rank > 0:
            serve(comm)
            return None
        leave_mpi_job()      # rank 0 starts the fluid solver, which is not a rank of this job
        return {"comm": comm}

    def _collective(self, op: str, *args):
        """Rank 0 tells the other ranks (waiting in `serve`) which call to make with it."""
        if self.comm is not None:
            self.comm.Ibarrier().Wait()                 # wakes the ranks waiting in _wait
            self.comm.bcast((op, args), root=0)
        return getattr(self, "_" + op)(*args)

    # LIGGGHTS resolves relative paths (and writes its outputs) against the
    # process cwd; the files transport runs in workdir, so do the same here.
    @contextmanager
    def _in_workdir(self):
        old = os.getcwd()
        os.chdir(self.workdir)
        try:
            yield
        finally:
            os.chdir(old)

    def _call(self, what: str, fn, *args):
        """One LIGGGHTS call, in workdir, under the watchdog (with the current timeout)."""
        self._watchdog.timeout = self.timeout
        with self._in_workdir(), self._watchdog.guard(
                f"DEM (LIGGGHTS, library) did not answer within {self.timeout:g} s to {what!r}; "
                f"log: {self.log_path}"):
            return fn(*args)

    def _cmd(self, cmd: str) -> None:
        if self._h is None:
            raise self.error("LIGGGHTS is not running (not started, closed, or failed before)")
        t0 = time.perf_counter()
        self._call(cmd, self._lib.lammps_command, self._h, cmd.encode())
        if cmd.split()[:1] == ["run"]:
            self.compute_seconds += time.perf_counter() - t0

    def start(self) -> None:
        self._collective("start")

    def _start(self) -> None:
        # "-screen none" would crash insertion (Region::reset_random prints to a NULL screen)
        screen = self.log_path.with_name(self.log_path.name + ".screen")
        args = [b"liggghts", b"-log", str(self.log_path).encode(), b"-screen", str(screen).encode()]
        argv = (ctypes.c_char_p * len(args))(*args)
        h = ctypes.c_void_p()
        if self.comm is None:
            self._call("lammps_open_no_mpi", self._lib.lammps_open_no_mpi, len(args), argv, ctypes.byref(h))
        else:
            from mpi4py import MPI
            handle = (ctypes.c_int if MPI._sizeof(MPI.Comm) == ctypes.sizeof(ctypes.c_int)
                      else ctypes.c_void_p).from_address(MPI._addressof(self.comm))
            self._call("lammps_open", self._lib.lammps_open, len(args), argv, handle, ctypes.byref(h))
        self._h = h
        self._call(f"input script {self.input_script}", self._lib.lammps_file, self._h,
                   str(self.input_script).encode())
        for c in ("fix sedflow_cfd all couple/cfd couple_every 0 mpi", FORCE_FIX, "run 0"):
            self._cmd(c)

    # -- raw access to LIGGGHTS's arrays (valid until the next command) ---------
    def _nlocal(self) -> int:
        return ctypes.cast(self._lib.lammps_extract_global(self._h, b"nlocal"), ctypes.POINTER(ctypes.c_int))[0]

    def _atom(self, name: str, n: int, cols: int = 0, ctype=ctypes.c_double) -> np.ndarray:
        p = self._lib.lammps_extract_atom(self._h, name.encode())
        if not p:
            raise self.error(f"lammps_extract_atom({name!r}) returned NULL")
        return self._as_array(p, n, cols, ctype)

    @staticmethod
    def _as_array(p: int, n: int, cols: int, ctype=ctypes.c_double) -> np.ndarray:
        """View (no copy) of a LAMMPS per-atom vector (cols=0) or array (T**,
        rows contiguous as allocated by LAMMPS's memory->create/grow)."""
        if cols:
            rows = ctypes.cast(p, ctypes.POINTER(ctypes.POINTER(ctype)))
            return np.ctypeslib.as_array(rows[0], shape=(n, cols))
        return np.ctypeslib.as_array(ctypes.cast(p, ctypes.POINTER(ctype)), shape=(n,))

    def _local_ids(self, n: int) -> np.ndarray:
        return self._atom("id", n, ctype=ctypes.c_int).astype(np.int64)  # tagint = int32 here

    def _require(self):
        if self._h is None:
            raise self.error("LIGGGHTS is not running (not started, closed, or failed before)")

    def state(self) -> ParticleState:
        return self._collective("state")

    def _state(self) -> ParticleState | None:
        """All grains sorted by id (on rank 0; the other ranks send theirs and get None)."""
        self._require()
        n = self._nlocal()
        if n == 0:
            e3, e = np.empty((0, 3)), np.empty(0)
            ids, typ, x, v, om, r = np.empty(0, np.int64), np.empty(0, np.int32), e3, e3, e3, e
        else:
            ids = self._local_ids(n)
            typ = self._atom("type", n, ctype=ctypes.c_int)
            x, v, om = (self._atom(k, n, 3) for k in ("x", "v", "omega"))
            r = self._atom("radius", n)
        step = ctypes.cast(self._lib.lammps_extract_global(self._h, b"ntimestep"), ctypes.POINTER(ctypes.c_int64))[0]
        dt = ctypes.cast(self._lib.lammps_extract_global(self._h, b"dt"), c_dp)[0]
        gathered = self._gather(ids, typ, x, v, om, r)
        if gathered is None:
            return None
        # LIGGGHTS reorders its atoms only when it sorts or exchanges them (every 1000
        # steps by default): until then the last permutation holds, and no argsort is needed
        ids = gathered[0]
        if self._order is None or not np.array_equal(self._order[0], ids):
            self._order = (ids, id_order(ids))    # ids is our own copy (astype/concatenate)
        return self.check_state(sorted_state(*gathered, step, dt, order=self._order[1]))  # copies

    def _gather(self, *arrays):
        """Per-atom arrays of every rank joined on rank 0 (None on the others); as they are
        on one rank."""
        if self.comm is None:
            return arrays
        parts = self.comm.gather(arrays, root=0)   # copies
        if self.comm.rank:
            return None
        return [np.concatenate(a) for a in zip(*parts)]

    @staticmethod
    def _lookup(ids: np.ndarray, local: np.ndarray):
        """Row in the id-sorted `ids` of each local atom, and whether it is there."""
        pos = np.minimum(np.searchsorted(ids, local), max(len(ids) - 1, 0))
        return pos, (ids[pos] == local if len(ids) else np.zeros(len(local), bool))

    def set_forces(self, ids, forces, drag=None) -> None:
        ids, forces, drag = self.check_forces(ids, forces, drag)
        if len(ids) > 1 and not (ids[1:] > ids[:-1]).all():    # _set_forces looks ids up sorted
            o = np.argsort(ids, kind="stable")
            ids, forces, drag = ids[o], forces[o], drag[o]
        self._collective("set_forces", ids, forces, drag)

    def _set_forces(self, ids, forces, drag) -> None:
        """Each rank takes the rows of its own atoms from the (id-sorted) arrays given."""
        self._require()
        n = self._nlocal()
        local = self._local_ids(n) if n else np.empty(0, np.int64)
        # Local order changes on reneighbouring: map by atom id. Between state() and here
        # LIGGGHTS has not run, so the map of the last exchange usually still holds.
        rows = self._rows
        stale = not (rows is not None and np.array_equal(rows[1], local) and np.array_equal(rows[0], ids))
        if self.comm is not None:
            stale = self.comm.allreduce(stale)           # the check below is collective
        if stale:
            pos, found = self._lookup(ids, local)
            known = int(found.sum()) if self.comm is None else self.comm.allreduce(int(found.sum()))
            if known != len(ids):
                raise ValueError(f"set_forces: {len(ids) - known} of the {len(ids)} ids are not "
                                 f"atoms of LIGGGHTS (e.g. {np.setdiff1d(ids, local)[:10].tolist()})")
            rows = self._rows = (ids.copy(), local.copy(), np.where(found, pos, -1))
        if n == 0:
            return
        row = rows[2]
        own = row >= 0           # unlisted particles get zero, like the files transport
        # the per-atom arrays of FORCE_FIX: dragforce (array), Ksl (vector); uf stays 0
        p = self._lib.lammps_extract_fix(self._h, b"dragforce", 1, 2, 0, 0)
        pk = self._lib.lammps_extract_fix(self._h, b"Ksl", 1, 1, 0, 0)
        if not (p and pk):
            raise self.error("lammps_extract_fix('dragforce' / 'Ksl') returned NULL")
        f, k = self._as_array(p, n, 3), self._as_array(pk, n, 0)
        if own.all():            # every local atom listed (the usual case): no mask
            # straight into LIGGGHTS' arrays ("clip": every row is valid; "raise" would
            # buffer the output)
            np.take(forces, row, axis=0, out=f, mode="clip")
            np.take(drag, row, out=k, mode="clip")
            return
        f[:] = 0.0
        k[:] = 0.0
        f[own] = forces[row[own]]
        k[own] = drag[row[own]]

    def force_arrays(self) -> dict | None:
        return self._collective("force_arrays")

    def _force_arrays(self) -> dict | None:
        self._require()
        n = self._nlocal()
        ids = self._local_ids(n) if n else np.empty(0, np.int64)
        f, tq = ((self._atom(k, n, 3).copy() if n else np.empty((0, 3))) for k in ("f", "torque"))
        gathered = self._gather(ids, f, tq)
        if gathered is None:
            return None
        ids, f, tq = gathered
        o = np.argsort(ids, kind="stable")
        return {"ids": ids[o], "f": f[o], "torque": tq[o]}

    def restore_force_arrays(self, arrays: dict) -> None:
        self._collective("restore_force_arrays", arrays)

    def _restore_force_arrays(self, arrays: dict) -> None:
        self._require()
        n = self._nlocal()
        if n == 0:
            return
        pos, found = self._lookup(arrays["ids"], self._local_ids(n))
        if not found.all():
            raise self.error("the checkpoint's force arrays do not hold every atom of the restart file")
        for k in ("f", "torque"):
            self._atom(k, n, 3)[:] = arrays[k][pos]

    def advance(self, nsteps: int) -> None:
        self.command(self.advance_command(nsteps))

    def command(self, cmd: str) -> None:
        self._collective("cmd", cmd)

    def close(self) -> None:
        self._watchdog.stop()
        if self._h is not None:
            self._collective("close")

    def _close(self) -> None:
        h, self._h = self._h, None
        self._call("lammps_close", self._lib.lammps_close, h)


def _wait(comm) -> None:
    """Until rank 0 makes its next call, without holding a core through the fluid's turn
    (MPI's blocking calls poll at 100 %): test a barrier, sleeping 10 us to 0.2 ms between.
    The longest sleep is the wake-up latency of the first call after the fluid's turn:
    at 1 ms, set_forces on 2 + 2 ranks took 1.44-1.52 ms an exchange, at 0.2 ms 0.96-1.06,
    the fluid's turn no slower (16.8-17.0 ms against 16.9-17.9; bench_parallel's 2+2 bed)."""
    req, pause = comm.Ibarrier(), 0.0
    while not req.Test():
        time.sleep(pause)
        pause = min(2 * pause + 1e-5, 2e-4)


def serve(comm) -> None:
    """The loop of MPI ranks 1..N-1: make each LIGGGHTS call rank 0 makes, until closed."""
    t = LibraryTransport(*comm.bcast(None, root=0), comm=comm)
    while True:
        _wait(comm)
        op, a = comm.bcast(None, root=0)
        getattr(t, "_" + op)(*a)
        if op == "close":
            return
