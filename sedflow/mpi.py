"""How sedflow starts a program on MPI ranks (OpenMPI's mpirun)."""


def mpirun(ranks: int, *options: str) -> list[str]:
    """The mpirun prefix for `ranks` ranks. As root (these machines); more ranks than
    slots allowed (the solvers take turns on the same cores); and the ranks that wait
    yield their core, where MPI would otherwise poll at 100 % on the cores the other
    solver is running on."""
    return ["mpirun", "--allow-run-as-root", "--oversubscribe", "--mca", "mpi_yield_when_idle", "1",
            *options, "-np", str(ranks)]
