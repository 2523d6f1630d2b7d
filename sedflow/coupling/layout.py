"""The layout of a coupled run's records: the files in the run folder's output/ and the
datasets in each. The writers (record.py) and every reader (the analyses, the tests)
take the names from here, so a renamed dataset is renamed for all of them.

particles.h5
    ids, type, radius                   once, at the first record (n,)
    exchange, time                      one row per record
    x, v, f_drag, f_explicit            one row per record, (n, 3) each
    momentum/fluid, momentum/particles  one row per exchange: the coupling force (N) each
                                        side received (their sum is zero up to round-off)

bed.h5 (where output.bed_interval > 0: the bed as the dune analysis sees it)
    x                                   once: the analysis' bin centres in x (1 dp bins)
    exchange, time                      one row per record
    h, q                                one row per record, (nx,) each: the interface
                                        height and the grain flux (m^2/s) per bin
    solid                               one row per record: the bed's solid fraction
    sums                                one row per record, (3,): the sums of u_x over all
                                        grains, those off the bed, the fast ones

fluid.h5 (and spinup_fluid.h5, the spin-up's, in the same layout)
    y_edges, y                          the cell layers in y: bounds and centres
    time                                one row per record
    eps_s, Ux                           plane means over x and z per layer: the solid
                                        fraction the fluid saw, the fluid's U_x
    U, UU                               plane means of U (3 components) and of its
                                        products U_i U_j in the order of PAIRS
    drag_x                              the x-momentum the fluid loses to the grains per
                                        unit volume (N/m^3), plane means
    driving/time, driving/gradient      one row per exchange: the pressure gradient
                                        meanVelocityForce applies (m/s^2)
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["BED", "FLUID", "OUTPUT", "PAIRS", "PARTICLES", "SPINUP_CHECKPOINT", "SPINUP_FLUID", "Records"]

OUTPUT = "output"                                            # the records' folder in a run folder
PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))    # the columns of UU: xx yy zz xy xz yz


class Records:
    """One file of a run's records: its name and its datasets, each an attribute that
    holds the dataset's name in the file (PARTICLES.x is "x", PARTICLES.momentum_fluid is
    "momentum/fluid"); a name that is not in the layout is an AttributeError."""

    def __init__(self, file: str, names: str = "", **paths: str):
        self.file = file
        self.datasets = {**{n: n for n in names.split()}, **paths}
        self.__dict__.update(self.datasets)

    def path(self, run_dir) -> Path:
        """The file in run folder `run_dir`."""
        return Path(run_dir) / OUTPUT / self.file

    def __repr__(self) -> str:
        return f"Records({self.file!r}, {self.datasets})"


PARTICLES = Records("particles.h5", "ids type radius exchange time x v f_drag f_explicit",
                    momentum_fluid="momentum/fluid", momentum_particles="momentum/particles")
BED = Records("bed.h5", "x exchange time h q solid sums")
FLUID = Records("fluid.h5", "y y_edges time eps_s Ux U UU drag_x",
                driving_time="driving/time", driving_gradient="driving/gradient")
SPINUP_FLUID = Records("spinup_fluid.h5", **FLUID.datasets)
SPINUP_CHECKPOINT = "spinup_checkpoint"      # in output/: the spin-up's checkpoints (spinup.py)
