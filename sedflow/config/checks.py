"""Checks across the sections of a case: time steps, models, ranks, geometry, sizes.

They depend on the case alone, never on the machine (that is machine.py, at the start
of a run). Each raises ValueError("dotted.key: what is wrong; the fix"), which
pydantic and errors.py turn into the one-line ConfigError.
"""
from __future__ import annotations

import math

import numpy as np

BED_PACKING = 0.6             # a settled bed's solid fraction, where the drag is strongest
RANDOM_PACKING_MAX = 0.35     # random insertion (insert/pack) reaches about this
# The tallest fluid cells at a bed's surface that still carry its flux, in dp, by how a
# grain samples the fluid (coupling.averaging.sample), from the tallest measured to hold
# on Case 2a's flat bed (docs/validation/reduction/table.md): the cell value 0.78x the
# laminar law on 0.77 dp cells and 1/45 of it on 1.54 dp; the value at the grain's
# centre (trilinear) 0.78x on 1.54 dp. The adjoint sample (smoothed trilinear) is
# unmeasured and held to the cell value's limit.
INTERFACE_CELL_MAX_DP = {"cell": 0.8, "adjoint": 0.8, "trilinear": 1.6}
INTERFACE_CELL_MEASURED = {
    "cell": "Case 2a's flat bed: 0.78x the laminar law on 0.77 dp cells, 1/45 of it on 1.54 dp",
    "adjoint": "unmeasured; held to the cell value's limit (Case 2a's flat bed, 1/45 of its flux on 1.54 dp)",
    "trilinear": "Case 2a's flat bed: 0.78x the laminar law on 1.54 dp cells; taller is unmeasured",
}


def check_case(cfg) -> None:
    """Every cross-section check, in order. Extreme values (say 1e300 or 1e-300 where
    the physics wants millimetres) can overflow or underflow what is derived from
    them; each check then names its key instead of failing on the arithmetic."""
    for check, key in ((_check_contact, "contact.stiffness"),
                       (_check_steps, "coupling.dem_steps_per_exchange"),
                       (_check_models, "coupling.forces"),
                       (_check_ranks, "fluid.ranks"),
                       (_check_fits, "domain.size"),
                       (_check_derived, "particles.density")):
        try:
            with np.errstate(all="ignore"):
                check(cfg)
        except ArithmeticError as e:
            raise ValueError(f"{key}: what it gives with the other values overflows or divides "
                             f"by zero ({e}); use values of physical size") from None


def _finite_positive(*values) -> bool:
    return all(math.isfinite(v) and v > 0 for v in values)


def _check_contact(cfg) -> None:
    c = cfg.contact_model
    if not (_finite_positive(c.mass, c.contact_time) and math.isfinite(c.gamman_pp)
            and math.isfinite(c.gamman_pw)):
        raise ValueError(f"contact.stiffness: {cfg.contact.stiffness:g} N/m on grains of "
                         f"{cfg.particles.diameter:g} m and {cfg.particles.density:g} kg/m^3 gives no "
                         "finite contact time or damping; use values of physical size")
    if not math.isfinite(sum(g * g for g in cfg.gravity)):
        raise ValueError("gravity: its magnitude overflows; use m/s^2 of physical size")


def _check_steps(cfg) -> None:
    if not _finite_positive(cfg.dem_dt, cfg.exchange_interval, cfg.cfd_dt):
        raise ValueError(f"coupling.dem_steps_per_exchange: the exchange interval "
                         f"({cfg.coupling.dem_steps_per_exchange} x a DEM step of {cfg.dem_dt:g} s) "
                         "is not a finite time; use fewer steps or set dem.timestep")
    ratio = cfg.exchange_interval / cfg.cfd_dt
    if not math.isfinite(ratio) or ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
        raise ValueError(
            f"coupling.dem_steps_per_exchange: exchange interval {cfg.exchange_interval:g} s "
            f"(= {cfg.coupling.dem_steps_per_exchange} x dem.timestep) is not a whole number of "
            f"CFD steps (fluid.timestep = {cfg.cfd_dt:g} s); make it a multiple")
    tc = cfg.contact_model.contact_time
    if cfg.dem_dt > tc / 10:
        raise ValueError(
            f"dem.timestep: {cfg.dem_dt:g} s is above a tenth of the contact time "
            f"({tc:.3g} s); use at most {tc / 10:.3g} s (sedflow suggests tc/50 = {tc / 50:.3g} s)")
    exchanges = cfg.coupling.end_time / cfg.exchange_interval
    if not math.isfinite(exchanges):
        raise ValueError(f"coupling.end_time: {cfg.coupling.end_time:g} s is more exchanges of "
                         f"{cfg.exchange_interval:g} s than can be counted; shorten it")
    if cfg.n_exchanges < 1:
        raise ValueError(f"coupling.end_time: {cfg.coupling.end_time:g} s is shorter than one "
                         f"exchange ({cfg.exchange_interval:.3g} s), so the run would have none; "
                         f"use at least {cfg.exchange_interval:.3g} s")


def _check_models(cfg) -> None:
    from sedflow.models import drag, forces  # late import: models import nothing from here
    c = cfg.coupling
    if c.drag not in drag.DRAG_LAWS:
        raise ValueError(f"coupling.drag: unknown drag law {c.drag[:40]!r}; "
                         f"choose one of {sorted(drag.DRAG_LAWS)}")
    if c.model == "B" and "pressure_gradient" in c.forces:
        raise ValueError("coupling.forces: model B already contains the pressure gradient in "
                         "its drag; remove 'pressure_gradient' or use coupling.model: A")
    if c.driving_gradient == "eps_f" and (c.model != "A" or cfg.fluid.mean_velocity is None):
        raise ValueError("coupling.driving_gradient: eps_f weights meanVelocityForce's gradient "
                         "as model A weights grad p; it needs coupling.model: A and a "
                         "fluid.mean_velocity, else set it to uniform")
    if c.order == "pipelined" and c.fluid_drag != "explicit":
        raise ValueError("coupling.order: pipelined runs the grains' interval alongside the fluid "
                         "step, so they cannot be driven toward the new fluid velocity the implicit "
                         "drag pairs with, and the momentum books would not close; set "
                         "coupling.fluid_drag: explicit, or coupling.order: sequential")
    if "added_mass" in c.forces and forces.AddedMass.CADD * cfg.fluid.rho >= cfg.particles.density:
        raise ValueError("coupling.forces: added_mass is explicit and unstable when "
                         "0.5 rho_f >= rho_p (light particles); remove it for this case")
    # in a packed bed the explicit added mass grows an odd-even oscillation of the fluid
    # with either fluid drag: 1b blew up at step 43 (explicit drag, 10 DEM steps per
    # exchange) and at step 53 (implicit, 5); SediFoam keeps the fluid's part implicit
    if "added_mass" in c.forces and cfg.particles.placement.kind == "bed":
        raise ValueError("coupling.forces: added_mass is explicit and, in a packed bed, grows an "
                         "odd-even oscillation of the fluid with either fluid drag (measured on "
                         "Case 1b); remove added_mass for a bed case")
    # model A with the implicit drag: on Case 1d (docs/validation, "Case 1 convergence
    # study") 2x the explicit flux and a jittering bed at 5, 2, 1 DEM steps per exchange,
    # and at 10 a settled bed does not stay at rest; the still-water bed check of
    # case2a_laptop fails at 6 (0.0047 m/s). It is the grains' explicit -Vp grad p: without
    # it, or with model B (the drag carries the pressure gradient, so it acts with each
    # grain's current velocity), the bed is at rest at 30 (docs/validation/numerics.md,
    # "A fluid step as large as the flow allows")
    if c.fluid_drag == "implicit" and c.model == "A" and cfg.particles.placement.kind == "bed":
        raise ValueError("coupling.fluid_drag: implicit with model A leaves a packed bed unstable (the "
                         "grains' explicit pressure-gradient force against the implicit drag: the "
                         "still-water bed check fails, and Case 1d's flux doubles); set coupling.model: "
                         "B with forces [buoyancy, lift] (coupling.scheme: implicit_b), or "
                         "coupling.fluid_drag: explicit")
    for i, name in enumerate(c.forces):
        if name not in forces.FORCES:
            raise ValueError(f"coupling.forces: unknown force {name[:40]!r}; "
                             f"choose from {sorted(forces.FORCES)}")
        if name in c.forces[:i]:
            raise ValueError(f"coupling.forces: {name!r} is listed twice and would act twice; "
                             "list each force once")


def _check_ranks(cfg) -> None:
    nx = cfg.domain.cells[0]
    if nx % cfg.fluid.ranks:
        raise ValueError(f"fluid.ranks: {cfg.fluid.ranks} ranks cannot divide the {nx} cells along x "
                         f"into equal slabs; use a divisor of {nx} (domain.cells[0])")


def _check_periodic_gravity_axis(cfg) -> None:
    """y periodic: either a fixed bed (every grain frozen) or a suspension (none frozen),
    whose mixture weight the fluid then carries as a mean pressure gradient."""
    pl, d, layers = cfg.particles.placement, cfg.particles.diameter, cfg.particles.frozen_layers
    if pl.kind == "lattice" and pl.region[3] <= layers * d:
        return                                                   # fixed bed
    if layers > 0:
        raise ValueError("particles.frozen_layers: with y periodic the grains are either all frozen "
                         "(a fixed bed: lattice region below frozen_layers diameters) or none "
                         "(a suspension, its weight balanced); set frozen_layers: 0 or freeze them all")
    if pl.kind == "bed":
        raise ValueError("particles.placement.kind: a bed settles onto the bottom wall and y periodic "
                         "has none; use random or lattice (a suspension) or domain.periodic y false")
    if cfg.gravity[0] or cfg.gravity[2]:
        raise ValueError("gravity: a suspension in a y-periodic box needs gravity along y only")
    if cfg.fluid.flow_direction[1]:
        raise ValueError("fluid.flow_direction: a suspension in a y-periodic box takes flow across "
                         "gravity only (no y component; the weight balance holds the y flux at zero)")


def _check_fits(cfg) -> None:
    """Plausibility of the geometry, the time steps and the drag, before any solver."""
    d, L, n = cfg.particles.diameter, cfg.domain.size, cfg.domain.cells
    pl, count = cfg.particles.placement, cfg.particles.count
    if not any(cfg.gravity):
        raise ValueError("gravity: must not be zero (the bed settles and Ga is defined by it)")
    if cfg.domain.periodic[1]:
        _check_periodic_gravity_axis(cfg)
    if d >= min(L):
        raise ValueError(f"particles.diameter: {d:g} m does not fit the domain {list(L)}; "
                         "use a smaller grain or a larger domain.size")
    if pl.kind == "single":
        if count != 1:
            raise ValueError(f"particles.count: placement 'single' makes one grain, not {count}; set count: 1")
        if not all(0 <= pl.position[a] <= L[a] for a in range(3)):
            raise ValueError(f"particles.placement.position: {list(pl.position)} is outside the domain {list(L)}")
    if pl.region is not None:
        r = pl.region
        for a, name in enumerate("xyz"):
            lo, hi = r[2 * a], r[2 * a + 1]
            top = math.inf if (a == 1 and pl.kind == "bed") else L[a]   # a bed settles from above
            if not (0 <= lo < hi <= top + 1e-12 * L[a]):
                raise ValueError(f"particles.placement.region: {name} from {lo:g} to {hi:g} must be "
                                 f"increasing and inside the domain (0 to {L[a]:g})")
        if pl.kind in ("random", "bed"):
            fill = count * math.pi / 6 * d ** 3 / ((r[1] - r[0]) * (r[3] - r[2]) * (r[5] - r[4]))
            if fill > RANDOM_PACKING_MAX:
                raise ValueError(f"particles.count: {count} grains fill {fill:.2f} of the region, "
                                 f"random insertion reaches about {RANDOM_PACKING_MAX}; enlarge "
                                 "particles.placement.region or lower the count")
    if pl.bed_shape is not None:
        _check_bed_shape(cfg)
    if pl.kind == "bed":
        _check_bed_fits(cfg)
    elif cfg.output.bed_interval:
        raise ValueError(f"output.bed_interval: a bed record needs a bed (particles.placement.kind is "
                         f"{pl.kind!r}); set it to 0 or settle a bed (kind: bed)")
    if pl.kind == "lattice" and pl.spacing < d:
        raise ValueError(f"particles.placement.spacing: {pl.spacing:g} m is below the diameter "
                         f"{d:g} m: the lattice grains would overlap")
    av = cfg.coupling.averaging
    if av.smoothing == "diffusion":
        for a, name in enumerate("xyz"):
            if av.bandwidth[a] * d > L[a]:
                raise ValueError(f"coupling.averaging.bandwidth: {av.bandwidth[a]:g} dp along {name} "
                                 f"is wider than the domain ({L[a] / d:.3g} dp); use at most that")
    if cfg.fluid.write_interval < cfg.cfd_dt * (1 - 1e-9):
        raise ValueError(f"fluid.write_interval: {cfg.fluid.write_interval:g} s is below the CFD step "
                         f"({cfg.cfd_dt:g} s); use a multiple of it")
    if cfg.fluid.mean_velocity:
        # a channel's peak is ~1.5x its bulk velocity over the fluid layer, which the bed
        # can halve: 3 |ub| as the velocity scale
        courant = 3 * abs(cfg.fluid.mean_velocity) * cfg.cfd_dt / (L[0] / n[0])
        if courant > 1:
            raise ValueError(f"fluid.timestep: the Courant number in x is about {courant:.2g} "
                             f"(3 x mean_velocity x step / cell width); keep it below 1 with a step "
                             f"of at most {cfg.cfd_dt / courant:.3g} s (or fewer DEM steps per exchange)")
    if cfg.coupling.fluid_drag == "explicit":
        rate = explicit_drag_rate(cfg) * cfg.cfd_dt
        if not math.isfinite(rate):
            raise ValueError("coupling.fluid_drag: the explicit drag's relaxation rate in a packed bed "
                             "is not a finite number for these grains and fluid; use values of "
                             "physical size, or coupling.fluid_drag: implicit")
        if rate > 1:
            fix = ("fewer DEM steps per exchange: at most "
                   f"{int(cfg.coupling.dem_steps_per_exchange / rate)}" if cfg.fluid.timestep == "auto"
                   else f"a fluid.timestep of at most {cfg.cfd_dt / rate:.3g} s")
            raise ValueError(f"coupling.dem_steps_per_exchange: the fluid's explicit drag relaxes the "
                             f"flow in a packed bed (eps_s {BED_PACKING}) by {rate:.2g} of the slip per "
                             f"CFD step (Ksl dt / (rho eps_f)); above 1 it overshoots and grows: use "
                             f"{fix}, or coupling.fluid_drag: implicit")


def _check_derived(cfg) -> None:
    """What goes into the run's metadata is a finite number (no overflow on the way)."""
    for key, value in cfg.derived().items():
        if not math.isfinite(value):
            raise ValueError(f"particles.density: the derived {key} is not a finite number with "
                             "these grains, fluid and gravity; use values of physical size")


def _bed_depth(cfg) -> float:
    """The depth of the flat bed the grains settle into (at BED_PACKING), m."""
    p, L = cfg.particles, cfg.domain.size
    return p.count * math.pi / 6 * p.diameter ** 3 / (L[0] * L[2] * BED_PACKING)


def _check_bed_shape(cfg) -> None:
    """A shaped bed fits: whole wavelengths in a periodic x, troughs above the frozen
    bottom (the flat bed, at about BED_PACKING, must be deep enough to carve)."""
    shape, p, L = cfg.particles.placement.bed_shape, cfg.particles, cfg.domain.size
    key = "particles.placement.bed_shape"
    if not cfg.domain.periodic[0]:
        raise ValueError(f"{key}: a bed form needs x periodic (domain.periodic[0]: true)")
    waves = L[0] / shape.wavelength
    if abs(waves - round(waves)) > 1e-6 * waves or round(waves) < 1:
        raise ValueError(f"{key}.wavelength: {shape.wavelength:g} m does not divide the box length "
                         f"{L[0]:g} m; use {L[0]:g}/n")
    depth = _bed_depth(cfg)
    floor = (p.frozen_layers + 2) * p.diameter
    if depth - shape.height < floor:
        need = math.ceil((floor + shape.height) / depth * p.count)
        raise ValueError(f"{key}.height: the flat bed is about {depth / p.diameter:.3g} dp deep, so "
                         f"troughs {shape.height / p.diameter:.3g} dp below its top come within 2 dp of "
                         f"the frozen bottom; raise particles.count to at least {need} or lower height")


def _check_bed_fits(cfg) -> None:
    """The settled bed stays below the channel's top (2 dp of fluid at the least), and
    the fluid cells at its surface are short enough for the bed to carry its flux."""
    d, depth, Ly = cfg.particles.diameter, _bed_depth(cfg), cfg.domain.size[1]
    if depth > Ly - 2 * d:
        raise ValueError(f"particles.count: the flat bed (about {depth / d:.3g} dp) does not "
                         f"fit under the channel's top ({Ly / d:.3g} dp); lower the count")
    tallest, sample = interface_cell_height(cfg), cfg.coupling.averaging.sample
    limit = INTERFACE_CELL_MAX_DP[sample]
    if tallest > limit * d and cfg.domain.bed_cells_check:
        better = ("; or let the grains see the fluid at their centre (coupling.averaging.sample: "
                  f"trilinear, which holds to {INTERFACE_CELL_MAX_DP['trilinear']:g} dp)" if sample != "trilinear" else "")
        raise ValueError(
            f"domain.cells: the fluid cells at the bed's surface (about {depth / d:.3g} dp up) are "
            f"{tallest / d:.2g} dp tall; with coupling.averaging.sample {sample} a bed carries its flux on "
            f"cells of at most {limit:g} dp ({INTERFACE_CELL_MEASURED[sample]}); use more cells in y or grade "
            f"them towards the bed (domain.grading_y) to at most {limit * d:.3g} m there{better}")


def interface_cell_height(cfg) -> float:
    """The tallest fluid cell within 1 dp of the settled flat bed's surface, m."""
    d, depth, e = cfg.particles.diameter, _bed_depth(cfg), cfg.domain.y_edges()
    near = (e[1:] > depth - d) & (e[:-1] < depth + d)
    return float(np.diff(e)[near].max())


def explicit_drag_rate(cfg) -> float:
    """Ksl / (rho eps_f) (1/s) in a packed bed at rest (slip -> 0): the rate at which an
    explicit fluid drag pulls the fluid toward the grains. Forward Euler overshoots when
    it times the CFD step exceeds 1 and diverges above 2."""
    from sedflow.models import drag as drag_laws
    d, rho, nu = cfg.particles.diameter, cfg.fluid.rho, cfg.fluid.nu
    eps_f = 1 - BED_PACKING
    K = float(drag_laws.make(cfg.coupling.drag).coefficient(np.zeros(1), np.full(1, d), np.full(1, eps_f),
                                                            rho, nu)[0])
    if cfg.coupling.model == "B":
        K /= eps_f                      # the drag carries the pressure gradient
    return K * BED_PACKING / (math.pi / 6 * d ** 3) / (rho * eps_f)
