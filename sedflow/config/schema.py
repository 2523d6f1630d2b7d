"""The sections of a case (domain, fluid, particles, ...): every key, its type, range
and default (pydantic). The case itself is caseconfig.py.

Checks of one section live with it; checks across sections are in checks.py, run by
`CaseConfig` once every section is valid. Every float is finite (`allow_inf_nan`), no
boolean passes for a number, and no integer is beyond what a float holds exactly.
"""
from __future__ import annotations

import math
import sys
from pathlib import PurePosixPath
from typing import Annotated, Literal, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .errors import shown
from sedflow.coupling.dem import TRANSPORTS

from .schemes import SCHEMES

BIG_INT = 2 ** 53                               # integers beyond this lose digits as floats


def _holds_int(ann) -> bool:
    return ann is int or any(_holds_int(a) for a in get_args(ann))


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _plain_numbers(cls, v, info):
        # YAML's true/false would otherwise pass as 1/0 for a number
        ann = cls.model_fields[info.field_name].annotation
        if isinstance(v, bool) and "bool" not in str(ann):
            raise ValueError(f"got {v!r}, a boolean, where a number or name is expected")
        if isinstance(v, (list, tuple)) and "bool" not in str(ann) and any(isinstance(x, bool) for x in v):
            raise ValueError(f"got {shown(list(v))}: a boolean where a number is expected")
        # an integer setting beyond 2**53 (given as an integer or as 1e16) would not come
        # back the same from a float; a float setting beyond the largest float is infinite
        limit = BIG_INT if _holds_int(ann) else sys.float_info.max
        items = v if isinstance(v, (list, tuple)) else [v]
        if any(isinstance(x, (int, float)) and not isinstance(x, bool) and abs(x) > limit for x in items):
            raise ValueError(f"a number beyond {limit:.3g}; use a value of physical size")
        return v


class Domain(_Strict):
    size: tuple[float, float, float] = Field(description="Lx, Ly, Lz in m (y is vertical)")
    cells: tuple[int, int, int] = Field(description="Nx, Ny, Nz")
    # blockMesh multi-grading in y: (fraction of Ly, fraction of Ny, expansion ratio) per part
    grading_y: list[tuple[float, float, float]] = [(1.0, 1.0, 1.0)]
    periodic: tuple[bool, bool, bool] = (True, False, True)
    bed_cells_check: bool = Field(True, description="false: allow fluid cells at a bed's surface taller "
                                  "than the input check's measured limit (a study of that limit itself: "
                                  "the bed will carry a fraction of its flux)")

    @model_validator(mode="after")
    def _check(self):
        if min(self.size) <= 0 or min(self.cells) < 1:
            raise ValueError("size must be > 0 and cells >= 1")
        g = np.array(self.grading_y, dtype=float).reshape(-1, 3)
        if (g <= 0).any() or abs(g[:, 0].sum() - 1) > 1e-6 or abs(g[:, 1].sum() - 1) > 1e-6:
            raise ValueError(f"grading_y: each part is (fraction of Ly, fraction of Ny, expansion "
                             f"ratio), all > 0, the fractions each summing to 1 (got sums "
                             f"{g[:, 0].sum():g} and {g[:, 1].sum():g})")
        return self

    def y_edges(self) -> np.ndarray:
        """The mesh's grid lines in y, as blockMesh (v1912 lineDivide) places them: each
        part gets round(fraction x Ny) cells (the last part the rest), spaced
        geometrically so that its last cell is `expansion` times its first."""
        ny, ly = self.cells[1], self.size[1]
        g = np.array(self.grading_y, dtype=float).reshape(-1, 3)
        edges, y0, used = [0.0], 0.0, 0
        for i, (fl, fn, ratio) in enumerate(g):
            n = ny - used if i == len(g) - 1 else int(ny * fn + 0.5)
            if n < 1:
                continue
            r = ratio ** (1 / (n - 1)) if n > 1 else 1.0
            widths = r ** np.arange(n)
            edges.extend(y0 + fl * ly * np.cumsum(widths) / widths.sum())
            y0, used = y0 + fl * ly, used + n
        return np.array(edges)


class Fluid(_Strict):
    nu: float = Field(gt=0, description="kinematic viscosity, m^2/s")
    rho: float = Field(gt=0, description="density, kg/m^3")
    timestep: Annotated[float, Field(gt=0)] | Literal["auto"] = Field("auto", description="CFD time step, s; auto: one per exchange")
    turbulence: Literal["laminar", "LES"] = "laminar"
    # kEqn: the paper's (Yoshizawa & Horiuti); WALE (Nicoud & Ducros 1999) puts no eddy
    # viscosity in laminar shear, so a coarse LES at low Re_tau is not damped back to laminar
    les_model: Literal["kEqn", "WALE"] = Field("kEqn", description="the LES sub-grid model (turbulence: LES)")
    mean_velocity: float | None = Field(None, description="bulk velocity in x held by meanVelocityForce, m/s")
    flow_direction: tuple[float, float, float] = Field((1.0, 0.0, 0.0), description="direction of "
                                                       "mean_velocity (normalised), e.g. [0, 1, 0]: upward")
    top: Literal["wall", "slip"] = "wall"
    bottom: Literal["wall", "slip"] = "wall"
    # poiseuille: a parabolic profile over the settled bed with the bulk velocity, so a
    # laminar run starts near its steady state instead of spending ~hf^2/nu spinning up
    # turbulent: a 1/7-power profile with near-bed streaks and vortices (LES spin-up; sedflow.foam.turbulent)
    # precursor: another run's developed flow, repeated over this box (sedflow.foam.precursor_fields)
    initial: Literal["rest", "poiseuille", "turbulent", "precursor"] = "rest"
    precursor: str | None = Field(None, description="with initial: precursor, the folder (relative to "
                                  "the project) of a run or kept spin-up holding case.yaml and fluid/0, "
                                  "whose box this one repeats a whole number of times in x and z on the "
                                  "same cells")
    perturbation: float = Field(0.0, ge=0, lt=1, description="random velocity added to the initial "
                                "flow above the bed, rms as a fraction of its peak (triggers LES turbulence)")
    spinup: float = Field(0.0, ge=0, description="simulated seconds of flow over the frozen settled bed "
                          "before the coupled run (`sedflow spinup`); 0: none")
    spinup_max: float = Field(0.0, ge=0, description="if above spinup: the spin-up goes on past `spinup`, "
                              "half of it at a time, until the driving gradient (the bed and wall stress) "
                              "has stopped drifting over its last half, for at most this many seconds; "
                              "0: exactly `spinup` (its drift is measured and reported either way)")
    write_interval: float = Field(0.1, gt=0, description="simulated seconds between OpenFOAM field writes")
    ranks: int = Field(1, ge=1, description="MPI ranks of sedflowFoam (decomposePar: slabs along x)")
    # the pressure-velocity coupling and its solves (system/fvSolution); what holds the
    # answer is measured in docs/validation/README.md ("The fluid's cost")
    correctors: int = Field(2, ge=1, le=10, description="PISO pressure correctors per CFD step")
    momentum_predictor: bool = Field(True, description="solve the momentum equation before the "
                                     "pressure correctors (false: the correctors alone)")
    p_tolerance: float = Field(1e-8, gt=0, lt=1, description="residual the final pressure solve of a "
                               "step reaches (normalised as OpenFOAM does; relTol 0)")

    @field_validator("flow_direction")
    @classmethod
    def _unit(cls, d):
        top = max(abs(c) for c in d)
        if not top > 0:
            raise ValueError("must not be zero; e.g. [1, 0, 0] (streamwise) or [0, 1, 0] (upward)")
        if not 0 < sum(c * c for c in d) < math.inf:     # scaled first where the squares over- or underflow
            d = tuple(c / top for c in d)
        n = sum(c * c for c in d) ** 0.5
        # a unit vector stays as it is, so that a case read back from its case.yaml
        # has the very direction it was written with
        return tuple(d) if abs(n - 1) <= 1e-15 else tuple(c / n for c in d)

    @model_validator(mode="after")
    def _check(self):
        if self.initial != "rest" and self.flow_direction != (1.0, 0.0, 0.0):
            raise ValueError(f"initial: {self.initial} is a profile in x over the bed; use initial: rest "
                             "for flow_direction other than [1, 0, 0]")
        if self.initial != "rest" and self.mean_velocity is None:
            raise ValueError(f"initial: {self.initial} is scaled to the bulk velocity; set "
                             "fluid.mean_velocity, or initial: rest")
        if self.initial == "precursor" and not self.precursor:
            raise ValueError("initial: precursor needs fluid.precursor, the folder of a run or kept "
                             "spin-up with case.yaml and fluid/0 (e.g. docs/validation/"
                             "case2b_span48_wale_laptop/spunup)")
        if self.precursor is not None:
            if self.initial != "precursor":
                raise ValueError("precursor: is read only with initial: precursor; set that, or remove precursor")
            parts = PurePosixPath(self.precursor).parts
            if not parts or self.precursor.startswith(("/", "~")) or ".." in parts or "\\" in self.precursor:
                raise ValueError(f"precursor: {self.precursor!r} must be a folder inside the project, "
                                 "relative to it, without '..' (e.g. docs/validation/<case>/spunup)")
            if self.perturbation > 0:
                raise ValueError("perturbation: perturbs a profile; a precursor's flow is already "
                                 "turbulent (set perturbation: 0)")
        if self.perturbation > 0 and self.initial == "rest":
            raise ValueError("perturbation: perturbs the initial profile; set initial: poiseuille "
                             "or turbulent (or perturbation: 0)")
        if self.spinup_max and self.spinup_max < self.spinup:
            raise ValueError(f"spinup_max: {self.spinup_max:g} s is below spinup ({self.spinup:g} s); "
                             "set it above spinup to let the spin-up go on until steady, or 0")
        if self.spinup_max > self.spinup and self.mean_velocity is None:
            raise ValueError("spinup_max: the spin-up's steadiness is read from meanVelocityForce's "
                             "driving gradient; set fluid.mean_velocity, or spinup_max: 0")
        return self


class BedShape(_Strict):
    """A bed form built into a settled flat bed (`sedflow settle`): the grains above
    the profile are removed and the rest settle again, as a bed is shaped by hand.
    The crest is at the flat bed's surface, the troughs `height` below it."""
    kind: Literal["sinusoid", "dune"]
    height: float = Field(gt=0, description="crest to trough, m")
    wavelength: float = Field(gt=0, description="m; the box holds a whole number of them")
    lee_angle: float = Field(30.0, gt=0, lt=90, description="dune: lee slope, degrees")
    crest: float | None = Field(None, ge=0, description="x of the first crest, m (default: half a wavelength)")

    @model_validator(mode="after")
    def _check(self):
        slope = math.tan(math.radians(self.lee_angle))
        if self.kind == "dune" and (slope == 0 or self.height / slope >= self.wavelength):
            raise ValueError(f"lee_angle: a lee of {self.lee_angle:g} degrees over {self.height:g} m "
                             "is longer than the wavelength; steepen it or lower height")
        return self

    def profile(self, x):
        """f(x) in [0, 1]: 1 at a crest, 0 at a trough. The dune rises linearly over its
        stoss and falls at lee_angle downstream (+x) of the crest."""
        crest = self.wavelength / 2 if self.crest is None else self.crest
        xi = np.mod(np.asarray(x, dtype=float) - crest, self.wavelength)    # 0 at a crest
        if self.kind == "sinusoid":
            return 0.5 * (1 + np.cos(2 * np.pi * xi / self.wavelength))
        lee = self.height / math.tan(math.radians(self.lee_angle))
        return np.where(xi < lee, 1 - xi / lee, (xi - lee) / (self.wavelength - lee))


class Placement(_Strict):
    """Where the grains start: one grain (`single`), random positions in `region`
    (`random`), or a bed settled from random positions in `region` under gravity with
    no fluid (`bed`, made by `sedflow settle`), optionally shaped (`bed_shape`)."""
    kind: Literal["single", "random", "bed", "lattice"]
    position: tuple[float, float, float] | None = None   # single
    region: tuple[float, float, float, float, float, float] | None = None  # xlo xhi ylo yhi zlo zhi
    seed: int = Field(12345, ge=0, lt=2 ** 31 - 2 ** 16, description="random seed (LIGGGHTS: the next prime above it)")
    spacing: float | None = Field(None, gt=0, description="lattice: simple cubic spacing, m")
    settle_speed: float = Field(2e-3, gt=0, description="bed: settled when every grain is slower, m/s")
    settle_quantile: float = Field(1.0, ge=0.99, le=1.0, description=(
        "bed: settled when this share of the grains is slower than settle_speed (1: every grain); below 1 a "
        "few rattlers, grains caged loose in the packing that bounce for 1e5 steps while the bed is still "
        "(the 71,642-grain seeded 2b bed of 2026-12-25 held its last 26,000 of 70,000 reshape steps at a "
        "kinetic energy of 2-4e-10 J, one grain's at 0.04 m/s), do not hold the bed up"))
    settle_max_steps: int = Field(400000, ge=1000)
    bed_shape: BedShape | None = None   # bed: a seeded bed form

    @model_validator(mode="after")
    def _check(self):
        if self.kind == "single" and self.position is None:
            raise ValueError("kind 'single' needs position: [x, y, z]")
        if self.kind != "single" and self.region is None:
            raise ValueError(f"kind '{self.kind}' needs region: [xlo, xhi, ylo, yhi, zlo, zhi]")
        if self.kind == "lattice" and self.spacing is None:
            raise ValueError("kind 'lattice' needs spacing (m)")
        if self.bed_shape is not None and self.kind != "bed":
            raise ValueError(f"bed_shape shapes a settled bed: it needs kind 'bed', not '{self.kind}'")
        return self

    def _lattice_axes(self):
        """Per axis the first site and the end of the sites (np.arange's start and stop)."""
        r, s = self.region, self.spacing
        return [(r[2 * a] + s / 2, r[2 * a + 1] - s / 2 + 1e-12 * s) for a in range(3)]

    def lattice_sites(self) -> int:
        """How many sites `lattice()` has, counted without building them (np.arange's
        length, ceil((stop - start) / step), per axis)."""
        per_axis = [(stop - start) / self.spacing for start, stop in self._lattice_axes()]
        if not all(math.isfinite(n) for n in per_axis):
            raise ValueError(f"placement.spacing: {self.spacing:g} m is too fine to count the lattice's "
                             "sites; use about a grain diameter")
        return math.prod(max(0, math.ceil(n)) for n in per_axis)

    def lattice(self):
        """Simple cubic lattice sites in the region, cell-centred (spacing/2 from its faces)."""
        axes = [np.arange(start, stop, self.spacing) for start, stop in self._lattice_axes()]
        X, Y, Z = np.meshgrid(*axes, indexing="ij")
        return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)


class Particles(_Strict):
    diameter: float = Field(gt=0, description="m")
    density: float = Field(gt=0, description="kg/m^3")
    count: int = Field(ge=1)
    placement: Placement
    frozen_layers: int = Field(0, ge=0, description="bed: grains below this many diameters are frozen")

    @model_validator(mode="after")
    def _check(self):
        if self.placement.kind == "lattice" and self.placement.lattice_sites() != self.count:
            raise ValueError(f"count: the lattice has {self.placement.lattice_sites()} sites, "
                             f"not {self.count}; set count to that")
        return self


class Contact(_Strict):
    stiffness: float = Field(gt=0, description="normal spring constant kn, N/m")
    restitution: float = Field(gt=0, le=1)
    friction: float = Field(ge=0)


class DEM(_Strict):
    timestep: Annotated[float, Field(gt=0)] | Literal["auto"] = Field("auto", description="DEM time step, s; auto: contact time / 50")
    transport: Literal[tuple(TRANSPORTS)] = "library"   # sedflow/coupling/dem: one module each
    # files: LIGGGHTS under its own mpirun; library: the coupling process itself on N
    # ranks (mpi4py), rank 0 running the loop
    ranks: int = Field(1, ge=1, description="MPI ranks of LIGGGHTS")


class Averaging(_Strict):
    """Particle <-> mesh transfer (sedflow/coupling/averaging.py)."""
    # sphere: linear in x, z and the sphere's exact volume per cell layer in y
    weights: Literal["cell", "trilinear", "sphere"] = "trilinear"
    smoothing: Literal["none", "diffusion"] = "none"
    bandwidth: tuple[float, float, float] = Field((4.0, 2.0, 4.0), description="in particle diameters, x y z; 0: no smoothing along that axis")
    steps: int = Field(3, ge=1, description="implicit pseudo-time steps of the diffusion")
    # true: the vertical smoothing stays inside the cell layers the grains touch, so no
    # deposited drag (or solid volume) reaches the clear fluid above a bed
    confine: bool = Field(False, description="keep the y smoothing within the layers the grains touch")
    # the fluid velocity a grain is driven toward: the adjoint of the deposit (exact
    # momentum pairing), or its own cell's value (SediFoam's UfSmooth 0) or trilinear
    # between cell centres, unsmoothed; with these two the difference from the adjoint
    # value goes to the fluid explicitly the next step, so momentum still balances.
    sample: Literal["adjoint", "cell", "trilinear"] = "adjoint"

    @model_validator(mode="after")
    def _check(self):
        if min(self.bandwidth) < 0:
            raise ValueError("bandwidth: each entry must be >= 0 (0 turns smoothing off on that axis)")
        return self


class Coupling(_Strict):
    scheme: Literal[tuple(SCHEMES)] | None = Field(None, description=(
        "named scheme (schemes.py): sets model, forces, fluid_drag and averaging keys under the "
        "entry's own, which win, and over those of the entries it extends and the defaults (layers.py)"))
    dem_steps_per_exchange: int = Field(ge=1)
    end_time: float = Field(gt=0, description="simulated time of the coupled run, s")
    # A: the fluid carries -eps_f grad p and the grains get -Vp grad p (force
    # `pressure_gradient`); B: the fluid carries -grad p and the grains feel it through
    # the drag divided by eps_f (Gidaspow 1994; Zhou et al. 2010). B needs no explicit
    # pressure force, which in dense beds goes unstable when lagged by an exchange.
    model: Literal["A", "B"] = "A"
    drag: str = "schiller_naumann"
    forces: list[str] = ["pressure_gradient", "buoyancy"]
    averaging: Averaging = Averaging()
    # implicit: the fluid carries Ksl (Us - U) with its new U; explicit: the fluid gets
    # the grains' drag K (v - u) of the last flow as a smoothed force, Ksl = 0 (SediFoam)
    fluid_drag: Literal["implicit", "explicit"] = "implicit"
    # where meanVelocityForce's driving gradient G acts: uniform, on the fluid of every cell
    # (what the fvOption does; model B's -grad p on the fluid); eps_f: eps_f G on the
    # fluid and nothing on the grains (lammpsFoam's UEqns.H, model A's eps_f grad p on the
    # fluid), applied as the extra force -rho (1 - eps_f) G with the G of the last exchange
    driving_gradient: Literal["uniform", "eps_f"] = "uniform"
    # sequential: each exchange runs LIGGGHTS' interval, then the fluid's step on the new
    # grains (the paper's algorithm); pipelined: the fluid's step runs alongside the
    # interval on the grains of the exchange before (both solvers busy at once; the fluid
    # sees the grains one exchange later). Pipelined needs the explicit fluid drag.
    order: Literal["sequential", "pipelined"] = "sequential"
    eps_s_max: float = Field(0.65, gt=0, lt=1, description="cap on the solid fraction seen by the fluid")
    timeout: float = Field(600.0, gt=0, description="seconds either solver may take for one exchange")


class Output(_Strict):
    particle_interval: int = Field(1, ge=1, description="exchanges between particle records")
    bed_interval: int = Field(0, ge=0, description="exchanges between bed records (output/bed.h5: the interface "
                              "h(x), the grain flux q(x), the velocity sums) and fluid.h5's plane means "
                              "(0: none, and fluid.h5 every particle_interval)")
    vtk_interval: int = Field(0, ge=0, description="exchanges between VTK particle snapshots (0: none)")
    checkpoint_interval: int = Field(0, ge=0, description="exchanges between checkpoints (0: none)")
    progress_interval: float = Field(5.0, gt=0, description="wall seconds between progress lines")
