# sedflow case catalogue. A case is one entry under `cases`; it is merged over `defaults`.
# Units: SI. y is vertical (gravity along -y); x is the flow direction.
defaults:
  fluid: {rho: 1000.0, nu: 1.0e-6, timestep: 1.0e-4, turbulence: laminar}
  particles: {diameter: 5.0e-4, density: 2500.0}
  contact: {stiffness: 20.0, restitution: 0.3, friction: 0.4}
  dem: {timestep: 5.0e-6, transport: library}
  coupling: {dem_steps_per_exchange: 20, drag: schiller_naumann,
             forces: [pressure_gradient, buoyancy]}

cases:
  # Issue 2 validation: one glass bead settling in still water (periodic in x, z).
  # Cells of 4 dp; the bead falls down a column of cell centres.
  settling:
    domain: {size: [0.016, 0.048, 0.016], cells: [8, 24, 8]}
    particles: {count: 1, placement: {kind: single, position: [0.009, 0.0445, 0.009]}}
    coupling: {end_time: 0.45, averaging: {weights: cell}}
    fluid: {write_interval: 0.05}
    output: {particle_interval: 10}

  # A small cloud settling onto the bottom wall: collisions and coupling together.
  cloud:
    domain: {size: [0.008, 0.016, 0.008], cells: [4, 8, 4]}
    particles: {count: 60, placement: {kind: random, region: [0, 0.008, 0.006, 0.014, 0, 0.008]}}
    dem: {timestep: 4.0e-6}
    coupling: {end_time: 0.3, dem_steps_per_exchange: 25}
    output: {particle_interval: 5}


  # ---- Case 1, "flat bed in motion" (paper Tables 1-2; SediFoam's BL24 input) ----
  # Entries starting with "_" are bases, not cases. Ubar = Re nu / Ly (meanVelocityForce
  # holds the domain average of U; the bed carries almost no flux).
  _case1:
    regime: flat bed in motion
    domain: {size: [0.016, 0.016, 0.008], cells: [16, 100, 4]}
    fluid: {nu: 5.0e-6, timestep: auto, initial: poiseuille, write_interval: 0.1}
    particles:
      count: 9341
      frozen_layers: 3
      placement: {kind: bed, region: [0, 0.016, 0, 0.024, 0, 0.008]}
    dem: {timestep: auto}
    coupling:
      end_time: 3.0
      # 10, not the authors' 20: at 20 the pressure-gradient force, held over the exchange,
      # drives a period-4-exchange oscillation of the whole packed bed (bed-mean vy 0.74
      # mm/s in still water, `sedflow bed-check case1a`; 6.5e-10 m/s at 10;
      # docs/validation/README.md, "A settled bed in still water must stay at rest")
      dem_steps_per_exchange: 10
      drag: syamlal_obrien
      # the authors' BL24 treatment (explicit smoothed fluid drag, model A with -Vp grad p,
      # lift, the grain's cell velocity, sigma = 1.41, 1.0, 1.41 dp) with its y smoothing
      # kept inside the layers the grains touch, so no drag reaches clear fluid (sedifoam:
      # 0.1-1.6 % of it above the bed; 1a, 1b: the same flux within 5 %). sedifoam in 1b
      # gives the regression's flux (1.00x) and moves 3 % with Ny doubled and 2 % with half
      # the exchange interval; the `sedflow` scheme (implicit drag, sphere kernel) gives
      # 0.25x / 0.48x in 1b / 1d at 3 s (docs/validation/README.md, "Sensitivity").
      scheme: sedifoam_confined
    output: {particle_interval: 200, progress_interval: 30, vtk_interval: 1000, checkpoint_interval: 2000}
  case1a: {extends: _case1, fluid: {mean_velocity: 0.1171875}}   # Re 375, Ly 32 dp
  case1b: {extends: _case1, fluid: {mean_velocity: 0.234375}}    # Re 750
  case1c: {extends: _case1, fluid: {mean_velocity: 0.3515625}}   # Re 1125
  case1d: {extends: _case1, fluid: {mean_velocity: 0.46875}}     # Re 1500
  case1e: {extends: _case1, domain: {size: [0.016, 0.014, 0.008]}, fluid: {mean_velocity: 0.0892857}}  # Re 250, Ly 28 dp
  case1f: {extends: _case1, domain: {size: [0.016, 0.014, 0.008]}, fluid: {mean_velocity: 0.1785714}}  # Re 500
  case1g: {extends: _case1, domain: {size: [0.016, 0.012, 0.008]}, fluid: {mean_velocity: 0.075}}      # Re 180, Ly 24 dp

  # The coupling benchmarks at the settings the cases use (benchmarks/): Case 1a's settled
  # bed and default scheme (bench_overhead, bench_parallel, bench_scaling's box), and the
  # reduced Case 2a bed (bench_dunes); a few hundred exchanges each.
  bench_overhead:
    extends: case1a
    coupling: {end_time: 0.03}
    output: {particle_interval: 100, progress_interval: 10, vtk_interval: 0, checkpoint_interval: 0}
  bench_dunes:
    extends: _case2a_laptop
    domain: {bed_cells_check: false}    # the bed of the sessions before the check, for comparison
    coupling: {end_time: 0.02}
    output: {particle_interval: 100, progress_interval: 10, vtk_interval: 0, checkpoint_interval: 0}

  # the faithful reduced 2a bed (case2a_laptop) for the same benchmark, beside the old one
  bench_dunes_faithful:
    extends: case2a_laptop
    coupling: {end_time: 0.02}
    output: {particle_interval: 100, progress_interval: 10, vtk_interval: 0, checkpoint_interval: 0}

  # Case 1a "as SediFoam": the authors' BL24 scheme (one key) on their graded mesh,
  # 20 cells over 0-8 mm shrinking 10x towards the bed, 40 + 40 uniform above.
  case1a_sedifoam:
    extends: case1a
    domain: {grading_y: [[0.5, 0.2, 0.1], [0.25, 0.4, 1.0], [0.25, 0.4, 1.0]]}
    coupling: {scheme: sedifoam}

  # Case 1's convergence study (`snakemake convergence`; docs/validation/convergence/): 1b
  # and 1d for 1 s (statistics over 0.5-1 s), the default scheme with its explicit fluid
  # drag at 10, 5, 2, 1 DEM steps per exchange (the CFD step is the exchange), at 10 with
  # the CFD step halved (two fluid steps per exchange: the DEM step tc/50, 4.3036e-6 s,
  # times 5) and at 10 with Ny doubled. The implicit drag's members are gone: the input
  # check refuses it for a bed, on what they measured (committed in convergence/: at 10
  # DEM steps per exchange the settled bed does not stay at rest, and on 1d at 2 and 1 it
  # converged to twice the explicit flux).
  _conv1b: {extends: case1b, coupling: {end_time: 1.0}}
  _conv1d: {extends: case1d, coupling: {end_time: 1.0}}
  conv1b_explicit: {extends: _conv1b, coupling: {fluid_drag: explicit},
                    sweep: {coupling.dem_steps_per_exchange: [10, 5, 2, 1]}, sweep_label: n}
  conv1d_explicit: {extends: _conv1d, coupling: {fluid_drag: explicit},
                    sweep: {coupling.dem_steps_per_exchange: [10, 5, 2, 1]}, sweep_label: n}
  # the fluid every 30 DEM steps (3x the CFD step above) with the implicit_b scheme (model B,
  # the fluid's drag implicit; issue 36), against the 10-step explicit runs
  conv1b_implicit_b: {extends: _conv1b, coupling: {scheme: implicit_b},
                      sweep: {coupling.dem_steps_per_exchange: [30, 10]}, sweep_label: n}
  conv1d_implicit_b: {extends: _conv1d, coupling: {scheme: implicit_b},
                      sweep: {coupling.dem_steps_per_exchange: [30]}, sweep_label: n}
  conv1b_explicit_dt2: {extends: _conv1b, coupling: {fluid_drag: explicit}, fluid: {timestep: 2.151797151168794e-05}}
  conv1d_explicit_dt2: {extends: _conv1d, coupling: {fluid_drag: explicit}, fluid: {timestep: 2.151797151168794e-05}}
  conv1b_explicit_ny2: {extends: _conv1b, coupling: {fluid_drag: explicit}, domain: {cells: [16, 200, 4]}}
  conv1d_explicit_ny2: {extends: _conv1d, coupling: {fluid_drag: explicit}, domain: {cells: [16, 200, 4]}}
  # The paper's remaining model terms on 1b (members of the study), each one change
  # against the 1 s default (conv1b_explicit_n10): added mass (Cadd 0.5, the fluid's DU/Dt
  # and the grain's lagged acceleration), eps_f G for the driving gradient (lammpsFoam's
  # UEqns.H; the default puts G on the fluid of every cell), and the authors' graded mesh
  # (case1a_sedifoam's: 20 cells over 0-8 mm shrinking 10x towards the bed, 40 + 40 above).
  # Added mass is not among them: in the packed bed it grows an odd-even oscillation with
  # either fluid drag (blown up at step 43 explicit, 10 steps; at step 53 implicit, 5), and
  # the input check refuses it for a bed (docs/validation, "The paper's remaining model terms").
  conv1b_eps_f_drive: {extends: _conv1b, coupling: {driving_gradient: eps_f}}
  conv1b_graded: {extends: _conv1b, domain: {grading_y: [[0.5, 0.2, 0.1], [0.25, 0.4, 1.0], [0.25, 0.4, 1.0]]}}
  # the pipelined order (the fluid's step alongside the grains' interval, the fluid seeing
  # the grains one exchange later) against the sequential default: it must hold 1b's
  # flux, hm and hf within their block errors
  conv1b_pipelined: {extends: _conv1b, coupling: {order: pipelined}}
  # The Case 1 series at 1 s (REDUCED: statistics over 0.5-1 s, not the paper's 1.5-3 s),
  # run to keep the grains' records that the KU2014b reading of hm needs (the committed
  # 3 s runs did not keep them); 1b and 1d at 1 s are conv1b_explicit_n10 and
  # conv1d_explicit_n10 (the same keys).
  case1a_1s: {extends: case1a, coupling: {end_time: 1.0}}
  case1c_1s: {extends: case1c, coupling: {end_time: 1.0}}
  case1e_1s: {extends: case1e, coupling: {end_time: 1.0}}
  case1f_1s: {extends: case1f, coupling: {end_time: 1.0}}
  case1g_1s: {extends: case1g, coupling: {end_time: 1.0}}

  # A tiny Case 1 for CI: a few hundred grains, a few hundred exchanges, whole pipeline.
  case1a_smoke:
    extends: case1a
    domain: {size: [0.004, 0.016, 0.002], cells: [4, 50, 2]}
    particles: {count: 560, placement: {kind: bed, region: [0, 0.004, 0, 0.024, 0, 0.002]}}
    coupling: {end_time: 0.03}
    output: {particle_interval: 20, progress_interval: 10, vtk_interval: 100}

  # ---- Case 2, dunes (paper Table 1, section 4.3, Table 3) ----
  # Paper scale is cluster work (SLURM profile): dunes take ~1000 bulk time units
  # t ub / H to form. mean_velocity is the domain average meanVelocityForce holds:
  # Re nu / Ly in a closed channel (H = hf/2), Re nu / (2 Ly) in an open one (H = hf).
  # 100 DEM steps per exchange (the authors' 2b input: DEM 2e-6 s, CFD 2e-4 s). The Case 1
  # scheme (sedifoam_confined: no drag in the clear fluid above the bed).
  _case2:
    fluid: {timestep: auto, initial: poiseuille, write_interval: 1.0}
    particles: {frozen_layers: 3}
    contact: {stiffness: 200.0, restitution: 0.3, friction: 0.4}
    dem: {timestep: auto, transport: files}
    coupling: {scheme: sedifoam_confined, dem_steps_per_exchange: 100, drag: syamlal_obrien}
    output: {particle_interval: 500, progress_interval: 60, vtk_interval: 5000, checkpoint_interval: 5000}
  # 2a small dune: laminar, walls top and bottom, Re 840, Ga 2.4. No published input:
  # the mesh is Table 1's, uniform. About 34 s = 1000 H/ub (H = 15.7 mm, ub 0.46 m/s).
  # 10 DEM steps per exchange, not 2b's 100: at nu 1.8e-5 (12x 2b's) the explicit fluid
  # drag in the bed relaxes the flow by 4.5 of the slip per 100-step CFD step and blows
  # up (the input check); at 20 steps (0.9) the bed does not stay at rest (`sedflow
  # bed-check case2a`: bed-mean vy oscillates by 4.7 mm/s); at 10, 7e-8 m/s.
  case2a:
    extends: _case2
    regime: small dune
    domain: {size: [0.156, 0.0384, 0.008], cells: [90, 100, 6]}
    fluid: {nu: 1.8e-5, mean_velocity: 0.39375, ranks: 6}
    particles:
      count: 79000
      placement: {kind: bed, region: [0, 0.156, 0, 0.036, 0, 0.008]}
    dem: {ranks: 16}
    coupling: {end_time: 35.0, dem_steps_per_exchange: 10}
  # 2b vortex dune: LES (kEqn), open channel (free-slip top), Re 6500, Ga 28.4, the flow
  # spun up for 20 flow-through times (20 Lx/ub = 9.2 s) over the frozen bed first.
  # Follows Table 1 where the authors' transport-vortex-dune input differs (their mesh is
  # 120 x 140 x 40 graded towards the bed, Ubar 0.34 an eps_f-weighted mean; endTime 50 s).
  case2b:
    extends: _case2
    regime: vortex dune
    domain: {size: [0.156, 0.0167, 0.04], cells: [120, 80, 40]}
    fluid: {nu: 1.5e-6, mean_velocity: 0.29192, turbulence: LES, top: slip, spinup: 9.2,
            perturbation: 0.1, ranks: 40}
    particles:
      count: 263000
      placement: {kind: bed, region: [0, 0.156, 0, 0.016, 0, 0.04]}
    dem: {ranks: 40}
    coupling: {end_time: 50.0}
  # Laptop versions (REDUCED, never held against Table 3): one bed wavelength (the box,
  # 156 dp) kept, everything else cut to finish in <= 45 min on 2 cores. Reductions, each
  # against the paper's entry above:
  # - span 8 -> 3 mm (2a), 40 -> 6 mm (2b); the bed 13 -> 7 dp (2a), 9 -> 7 dp (2b) deep:
  #   15,000 and 30,000 grains instead of 79,000 and 263,000 (a 25,000-grain 2b bed on
  #   8 mm settled 5 dp deep, 3 dp of it mobile: too thin for a 7 dp dune; 2a on a 4 mm
  #   span with 20,000 grains took 60 min);
  # - contact stiffness 200 -> 20 N/m (Case 1's; dt = tc/50 = 4.3e-6 s instead of 1.4e-6 s);
  # - mesh 90 x 50 x 2 (2a: 1.7 x 0.77 x 1.5 mm), 60 x 40 x 4 (2b: 2.6 x 0.42 x 1.5 mm);
  # - 50 DEM steps per exchange in 2b (CFD dt 2.2e-4 s, the authors' 2e-4); 6 in 2a (CFD dt
  #   2.6e-5 s: its explicit fluid drag needs it, 0.85 of the slip per step; 50 blew up);
  # - duration 0.35 s (2a: 10 H/ub) and 0.3 s after one flow-through time of spin-up
  #   (2b: 0.46 s), against ~1000 H/ub for a dune to form: what they show is the whole
  #   chain on a real bed, and the bed forms (or their absence) measured;
  # - grains inserted in the lowest 12 mm (2a) / 10 mm (2b) instead of the channel, so
  #   the settling is a shorter fall (the bed they settle into is the same).
  # the Case 2a laptop bed as it was until the reduction table (issue 32): 156 mm box,
  # 90 x 50 x 2 cells (1.54 dp at the bed, refused by the input check since), the grains
  # seeing their cell's fluid velocity; bench_dunes keeps it so that its figures compare
  # across sessions
  _case2a_laptop:
    extends: case2a
    domain: {size: [0.156, 0.0384, 0.003], cells: [90, 50, 2]}
    fluid: {ranks: 1}
    particles: {count: 15000, placement: {kind: bed, region: [0, 0.156, 0, 0.012, 0, 0.003]}}
    contact: {stiffness: 20.0}
    dem: {ranks: 1, transport: library}
    coupling: {end_time: 0.35, dem_steps_per_exchange: 6}
    output: {particle_interval: 800, vtk_interval: 8000, checkpoint_interval: 8000}
  # The laptop 2a flat bed (REDUCED): the reduction table's run with the paper's mesh
  # criterion (cells below a grain at the bed: 0.4 dp up to 6.4 mm, graded above; the
  # grains see their cell's velocity, as SediFoam's) carries 1.14x the laminar law at
  # Phi_Pois 0.186 over 0.6-1.2 s (flat2a_graded, the same settings). Beside the
  # reductions above: a box of 39 mm = 78 dp (3,750 grains; the paper's 156 mm) for a flat
  # bed's flux, not a dune's wavelength (the formation and seeded entries keep a whole
  # wavelength, 78 mm); 1.2 s, statistics over 0.6-1.2 s.
  case2a_laptop:
    extends: _case2a_laptop
    domain:
      size: [0.039, 0.0384, 0.003]
      cells: [22, 72, 2]
      grading_y: &bed_graded72 [[0.1666667, 0.4444444, 1.0], [0.4166667, 0.2777778, 6.0], [0.4166666, 0.2777778, 0.1666667]]
    particles: {count: 3750, placement: {kind: bed, region: [0, 0.039, 0, 0.012, 0, 0.003]}}
    coupling: {end_time: 1.2}
    output: {particle_interval: 200, vtk_interval: 0, checkpoint_interval: 10000}
  case2b_laptop:
    extends: case2b
    domain: {size: [0.156, 0.0167, 0.006], cells: [60, 40, 4]}
    # at least 0.46 s of spin-up (0.86 flow-through times), then on until the bed stress is
    # steady (fluid.spinup_max), at most 4x that: the paper's 9.2 s is 20 flow-throughs
    fluid: {spinup: 0.46, spinup_max: 1.84, ranks: 1}
    particles: {count: 30000, frozen_layers: 2, placement: {kind: bed, region: [0, 0.156, 0, 0.010, 0, 0.006]}}
    contact: {stiffness: 20.0}
    dem: {ranks: 1, transport: library}
    # the grains see the fluid at their centre: the cell value is refused on its 0.84 dp cells
    coupling: {end_time: 0.3, dem_steps_per_exchange: 50, averaging: {sample: trilinear}}
    output: {particle_interval: 100, vtk_interval: 1000, checkpoint_interval: 1000}

  # Case 2a's formation run (REDUCED; issue 33; `snakemake formation`): case2a_laptop's
  # flat bed on a box one Table 3 wavelength long (78 mm = 156 dp, 7,500 grains, 44 cells
  # of 1.77 mm), from the flat settled bed to 1000 H/ub of its own flow: 40 s at its
  # measured H = hf/2 = 17.3 mm and ub = 0.437 m/s (H/ub 0.0395 s; the paper's 2a, H 16.0 mm
  # and ub 0.47 m/s at the same Re_bulk 840, takes 34 s). The implicit_b scheme with
  # the fluid every 30 DEM steps (2.4x cheaper than the default's 6; on the flat 2a bed it
  # carries +6 % of the default's flux and the same hm: docs/validation/numerics.md). Its
  # bed record (h(x), q(x) every 800 exchanges = 0.1 s) and latest checkpoint are kept in
  # docs/validation/case2a_formation_laptop/, from which any machine continues it.
  case2a_formation_laptop:
    extends: case2a_laptop
    domain: {size: [0.078, 0.0384, 0.003], cells: [44, 72, 2]}
    particles: {count: 7500, placement: {kind: bed, region: [0, 0.078, 0, 0.012, 0, 0.003]}}
    coupling: {scheme: implicit_b, dem_steps_per_exchange: 30, end_time: 40.0}
    output: {particle_interval: 16000, bed_interval: 800, vtk_interval: 0, checkpoint_interval: 8000}

  # Which wavelengths does the formation set-up let grow? (issue 33, step 4; REDUCED) A
  # sinusoid 0.5 dp from crest to trough carved into case2a_laptop's flat bed (39 mm box,
  # 3,750 grains), one, two or three waves in the box (78, 39, 26 dp), the formation run's
  # scheme; 2 s (59 H/ub) each, the seeded mode's amplitude fitted over the whole record.
  growth2a:
    extends: case2a_laptop
    particles: {placement: {bed_shape: {kind: sinusoid, height: 0.00025, wavelength: 0.039}}}
    coupling: {scheme: implicit_b, dem_steps_per_exchange: 30, end_time: 2.0}
    output: {particle_interval: 4000, bed_interval: 400, vtk_interval: 0, checkpoint_interval: 4000}
    sweep: {particles.placement.bed_shape.wavelength: [0.039, 0.0195, 0.013]}
    sweep_label: lambda

  # Case 2b's flat bed with an LES that keeps its turbulence (issue 32, REDUCED): on
  # case2b_laptop's mesh the spin-up's turbulence decays (docs/validation/case2b_laptop/
  # spinup_decay.json: its 6 mm span is ~100 wall units, its 2.6 x 1.5 mm cells 47 x 27).
  # Here the span is 16 dp (8 mm) and the cells 1.3 x 0.42 x 1.0 mm, on a box one Table 3
  # wavelength long (78 mm), the bed as deep (20,000 grains): 19,200 cells against 9,600.
  case2b_span16_laptop:
    extends: case2b_laptop
    domain: {size: [0.078, 0.0167, 0.008], cells: [60, 40, 8]}
    particles: {count: 20000, placement: {kind: bed, region: [0, 0.078, 0, 0.010, 0, 0.008]}}
  # Does the same LES keep its turbulence when started near its cycle (issue 32)? From a
  # 1/7-power profile with near-bed streaks and vortices in wall units (fluid.initial:
  # turbulent) instead of Poiseuille with 10 % white noise; 1 s of spin-up, measured.
  case2b_span16_turb_laptop:
    extends: case2b_span16_laptop
    fluid: {initial: turbulent, spinup: 1.0, spinup_max: 0}
  # ... and with a span that holds it: les_check keeps its LES turbulent (rough-wall log
  # law within 6 %) over a 20 mm span, ~400 wall units; 6 and 8 mm are 100-160, about the
  # minimal channel's. Here 24 mm = 48 dp (~400 wall units at u_tau 0.025 m/s) on a 39 mm
  # box (~650), the cells as the paper's (1.3 x 0.42 x 1.0 mm), the bed as deep (30,000 grains)
  case2b_span48_laptop:
    extends: case2b_span16_turb_laptop
    domain: {size: [0.039, 0.0167, 0.024], cells: [30, 40, 24]}
    particles: {count: 30000, placement: {kind: bed, region: [0, 0.039, 0, 0.010, 0, 0.024]}}
    coupling: {end_time: 0.5}
  # ... and with the WALE sub-grid model instead of the paper's kEqn: kEqn leaves an eddy
  # viscosity of ~1.2 nu in the laminar shear over the bed of the relaminarised 8 mm run
  # (case2b_span16_turb_laptop's final fields), which damps the near-bed streaks; WALE's
  # vanishes in pure shear (Nicoud & Ducros 1999)
  case2b_span48_wale_laptop:
    extends: case2b_span48_laptop
    fluid: {les_model: WALE}

  # ---- Case 2a flat-bed reductions (issue 32; `snakemake reduction`,
  # docs/validation/reduction/): REDUCED, never held against the paper's 2a run. Each
  # changes one thing against flat2a_ny50 (_case2a_laptop's set-up: 50 cells in y, 1.54 dp
  # tall at the bed, kn 20 N/m, span 6 dp, bed 7 dp deep, the fluid's cell value at each
  # grain), on a quarter of its box (39 mm = 78 dp long, 3,750 grains; a flat periodic
  # bed's flux should not depend on the length, not measured here). 1.2 s each;
  # statistics over 0.6-1.2 s once the flux has stopped drifting.
  _flat2a:
    extends: case2a_laptop
    domain: {cells: [22, 50, 2], grading_y: [[1.0, 1.0, 1.0]]}
  flat2a_ny50: {extends: _flat2a, domain: {bed_cells_check: false}}   # the refused mesh, measured
  flat2a_ny100: {extends: _flat2a, domain: {cells: [22, 100, 2]}}
  # 0.4 dp up to 6.4 mm (the bed top is at ~3.5 mm), then graded 0.57 -> 3.4 dp to mid
  # channel and back down to the top wall: 72 cells (case2a_laptop's mesh)
  flat2a_graded:
    extends: _flat2a
    domain: {cells: [22, 72, 2], grading_y: *bed_graded72}
  # can cells 1.5 dp tall hold if each grain sees the fluid velocity at its centre?
  flat2a_ny50_trilinear: {extends: _flat2a, coupling: {averaging: {sample: trilinear}}}
  # the rest change one thing against flat2a_graded: the paper's contact stiffness (the
  # DEM step tc/50 shrinks 3.2x; 19 DEM steps per exchange keep the CFD step), the
  # paper's span (8 mm = 16 dp, its 6 cells of 1.33 mm), the bed's surface carved (a
  # 1 dp sinusoid one box long cut into the settled bed and settled again)
  # (these two cost 2-3x the others: 1.0 s, statistics over 0.5-1 s)
  flat2a_kn200: {extends: flat2a_graded, contact: {stiffness: 200.0},
                 coupling: {dem_steps_per_exchange: 19, end_time: 1.0}}
  flat2a_span16:
    extends: flat2a_graded
    domain: {size: [0.039, 0.0384, 0.008], cells: [22, 72, 6]}
    particles: {count: 10000, placement: {kind: bed, region: [0, 0.039, 0, 0.012, 0, 0.008]}}
    coupling: {end_time: 1.0}
  # the implicit_b scheme with the fluid every 30 DEM steps (issue 36), against flat2a_graded
  flat2a_implicit_b30: {extends: flat2a_graded, coupling: {scheme: implicit_b, dem_steps_per_exchange: 30}}
  # the same scheme at the explicit run's 6 steps: what of the difference is the model's, what the step's
  flat2a_implicit_b6: {extends: flat2a_graded, coupling: {scheme: implicit_b}}
  # the paper's bed depth, 13 dp (the rows above: 7 dp), on flat2a_implicit_b30's scheme:
  # 6,964 grains, the 0.4 dp cells kept up to ~6 dp above the surface and the core's 40
  # cells as flat2a_graded's (87 cells in y). The fluid every 10 DEM steps: `sedflow
  # bed-check` holds this bed at rest at 10 (3.2e-10 m/s) and not at 20 (2.1e-5, the limit
  # 2.0e-5) or 30 (0.015 m/s: the deeper bed vibrates where the 7 dp one stays at rest)
  flat2a_deep13:
    extends: flat2a_implicit_b30
    domain: {cells: [22, 87, 2],
             grading_y: [[0.2447917, 0.5402299, 1.0], [0.3776042, 0.2298851, 6.0], [0.3776041, 0.229885, 0.1666667]]}
    particles: {count: 6964, placement: {kind: bed, region: [0, 0.039, 0, 0.018, 0, 0.003]}}
    coupling: {dem_steps_per_exchange: 10}
  # ... at 30 steps, as flat2a_implicit_b30 (run first; its bed fails the bed check)
  flat2a_deep13_n30: {extends: flat2a_deep13, coupling: {dem_steps_per_exchange: 30}}
  flat2a_carved:
    extends: flat2a_graded
    particles: {placement: {bed_shape: {kind: sinusoid, height: 0.0005, wavelength: 0.039}}}

  # ---- Case 2 seeded: a dune carved into the settled bed (`bed_shape`), to measure its
  # migration, shape and growth in seconds instead of waiting ~1000 H/ub for one to form.
  # Table 3: height 2 dp (2a) / 7 dp (2b), read as crest to trough; wavelength 156 dp =
  # 78 mm, which is half the 156 mm (312 dp) box of Table 1: two dunes in the paper's box
  # (K&U's DNS 140-154 dp and the experiments' 130-150 dp agree with 156 dp, not 312 dp).
  # Lee at 30 degrees (near the repose angle of mu 0.4 spheres). More grains than the
  # formation runs so that the troughs keep the flat bed's depth below them.
  case2a_seeded:
    extends: case2a
    particles:
      count: 90000
      placement:
        kind: bed
        region: [0, 0.156, 0, 0.036, 0, 0.008]
        bed_shape: {kind: dune, height: 0.001, wavelength: 0.078, lee_angle: 30.0}
    coupling: {end_time: 10.0}
  case2b_seeded:
    extends: case2b
    particles:
      count: 350000
      placement:
        kind: bed
        region: [0, 0.156, 0, 0.016, 0, 0.04]
        bed_shape: {kind: dune, height: 0.0035, wavelength: 0.078, lee_angle: 30.0}
    coupling: {end_time: 10.0}
  # Laptop versions (REDUCED, seeded, never held against Table 3 as a formation run).
  # Reductions against the seeded entries above, each:
  # - the box 156 -> 78 mm long: one wavelength (periodic in x), not two;
  # - span 8 -> 3 mm (2a), 40 -> 6 mm (2b); 8,400 and 24,700 grains settled 8.5 and 11.5 dp
  #   deep before carving (the paper's 2a bed is 13.8 dp, 2b 9.2 dp);
  # - mesh, contact stiffness, DEM steps per exchange as the laptop formation runs
  #   (case2a_laptop, case2b_laptop), kn 20 N/m: 45 x 50 x 2 cells (2a, the same cells),
  #   60 x 40 x 4 (2b: cells half as long, 1.3 mm, so the lee spans 5 of them);
  # - 0.93 s (2a: Table 3's 0.004 ub moves a crest 3.4 dp) and 0.7 s after a 0.46 s spin-up
  #   (2b: 0.016 ub, 7.6 dp), against ~1000 H/ub for a dune to form.
  # Continue one to a longer time: raise coupling.end_time and run again (it resumes).
  case2a_seeded_laptop:
    extends: case2a_laptop
    domain: {size: [0.078, 0.0384, 0.003], cells: [45, 72, 2]}
    particles:
      count: 8400
      placement:
        kind: bed
        region: [0, 0.078, 0, 0.012, 0, 0.003]
        bed_shape: {kind: dune, height: 0.001, wavelength: 0.078, lee_angle: 30.0}
    coupling: {end_time: 0.93}
    output: {particle_interval: 800, vtk_interval: 8000, checkpoint_interval: 4000}
  # the same bed with a sinusoid of half the height (1 dp): does the amplitude grow?
  case2a_seeded_small_laptop:
    extends: case2a_seeded_laptop
    particles:
      placement:
        bed_shape: {kind: sinusoid, height: 0.0005, wavelength: 0.078}
  case2b_seeded_laptop:
    extends: case2b_laptop
    domain: {size: [0.078, 0.0167, 0.006], cells: [60, 40, 4]}
    particles:
      count: 24700
      placement:
        kind: bed
        region: [0, 0.078, 0, 0.0167, 0, 0.006]
        bed_shape: {kind: dune, height: 0.0035, wavelength: 0.078, lee_angle: 30.0}
    coupling: {end_time: 0.7}
    output: {particle_interval: 100, vtk_interval: 500, checkpoint_interval: 500}

  # The seeded vortex dune on the set-up whose flat bed carries Wong-Parker's flux (issue
  # 32; REDUCED, seeded): case2b_span48_wale_laptop's flow (WALE, a 24 mm span that keeps
  # the LES turbulent, the paper's 1.3 x 0.42 x 1.0 mm cells) over case2b_seeded_laptop's
  # dune (7 dp high, one 156 dp wavelength) and bed (11.5 dp deep before carving: 98,800
  # grains; the input check wants the troughs 2 dp above the frozen bottom, which the
  # paper's 9.2 dp bed does not give). The spin-up over the frozen dune starts from
  # that flat run's developed flow repeated twice along x (fluid.initial: precursor, its
  # kept sixth second) instead of spending six seconds becoming turbulent: at least 1 s,
  # on until the bed stress is steady, at most 3 s; then 0.7 s coupled, as
  # case2b_seeded_laptop (Table 3's 0.016 ub moves the crest ~9 dp in it).
  case2b_seeded_wale_laptop:
    extends: case2b_seeded_laptop
    domain: {size: [0.078, 0.0167, 0.024], cells: [60, 40, 24]}
    fluid: {les_model: WALE, initial: precursor, precursor: docs/validation/case2b_span48_wale_laptop/spunup,
            perturbation: 0.0, spinup: 1.0, spinup_max: 3.0}
    particles: {count: 98800, placement: {region: [0, 0.078, 0, 0.0167, 0, 0.024]}}
    coupling: {end_time: 0.7}

  # Fig. 9's flow check (issue 21): the flow alone over the frozen seeded 2b dune, on a
  # mesh that resolves the separation behind its crest. The laptop mesh cannot: its
  # 1.3 x 0.42 x 1.5 mm cells put the 6 mm lee in 4.6 cells and the 6 mm span in 4, and
  # nothing sheds. REDUCED, flow only, never a dune run (no `regime`): the spin-up stage
  # alone, `fluid.spinup` s of LES over the settled, shaped bed of case2b_seeded_laptop
  # (the same grains, held frozen); the coupled run is not part of it (end_time is only a
  # placeholder). Mesh criterion: the finest the averaged bed allows, a grain diameter in
  # x and z and half of one in y (the bed is seen as eps_s smoothed over ~1-2 dp; finer
  # cells resolve that smoothing, not the grains): dx = dz = 0.5 mm, dy = 0.25 mm from
  # 2.5 mm (below the troughs) to 8.5 mm (2.5 mm above the crest), so the 3.5 mm crest is
  # 14 cells high and its 6-7 mm lee 12-14 cells long; 1.25 mm in the frozen bed below and
  # graded 0.25 -> 0.74 mm up to the free-slip top. Reductions against case2b_seeded: box
  # and bed as case2b_seeded_laptop (78 x 16.7 x 6 mm: one wavelength, a span of 1.7 dune
  # heights), contact kn 20 N/m (it only sets the exchange interval here), and the time:
  # 0.2 s = 1.0 flow-through time Lx/ub (ub 0.39 m/s; 23 dune-height times Hd/ub) against
  # case2b's 9.2 s (20), so the outer flow is still relaxing from the initial profile;
  # the mean behind the crest is taken over its second half. CFD step 2.5e-4 s (one per
  # exchange: the explicit drag's 0.69 of the slip per step allows no more), Courant 0.51
  # in the first steps, <= 0.35 after 0.1 s. 82,368 cells: 38 min wall at 1 rank beside 6
  # other solver processes (8.9 min of sedflowFoam CPU). Fluid snapshots every 20 steps
  # (output/spinup_vtk/); Fig. 9: rule case2b_seeded_les (analysis/dune_les.py).
  case2b_seeded_les:
    extends: case2b_seeded_laptop
    regime: null
    domain: {cells: [156, 44, 12],
             grading_y: [[0.15, 0.0454545, 1.0], [0.36, 0.5454545, 1.0], [0.49, 0.4090910, 2.96]]}
    fluid: {spinup: 0.2, write_interval: 0.1}
    coupling: {dem_steps_per_exchange: 58, end_time: 0.001, averaging: {sample: cell}}   # as it was run (0.5 dp cells)
    output: {particle_interval: 20, vtk_interval: 20, checkpoint_interval: 0}

  # ---- Case 3, suspended load (paper Table 1, section 4.4, Figs. 11-18) ----
  # LES (kEqn) in an open channel (free-slip top) over a ~10 dp bed, Re 48,000, Ga 42.9,
  # the flow spun up for 20 flow-through times (20 Lx/ub = 3 s) over the frozen bed.
  # Table 1 wins over the authors' transport-suspended input where they differ (theirs:
  # 121.25 mm long, mesh 140 x 65 x 60 graded 10 in y, kn 2000 with damping 56000, mu 0.1).
  # mean_velocity = ub hf / Ly with hf ~ 35 mm (bed 5 mm): 0.7 for ub 0.8 m/s.
  case3:
    regime: suspended
    domain: {size: [0.12, 0.04, 0.06], cells: [120, 65, 60]}
    fluid: {nu: 1.0e-6, mean_velocity: 0.7, timestep: auto, turbulence: LES, top: slip,
            initial: poiseuille, perturbation: 0.1, spinup: 3.0, write_interval: 0.5, ranks: 60}
    particles:
      diameter: 0.0005
      density: 2650.0
      count: 330000
      frozen_layers: 2
      placement: {kind: bed, region: [0, 0.12, 0, 0.04, 0, 0.06]}
    contact: {stiffness: 200.0, restitution: 0.01, friction: 0.6}
    dem: {timestep: auto, transport: files, ranks: 60}
    coupling: {scheme: sedifoam_confined, dem_steps_per_exchange: 100, drag: syamlal_obrien, end_time: 10.0,
               averaging: {sample: trilinear}}   # the grains see the fluid at their centre: the cell value is refused on 1.23 dp cells
    output: {particle_interval: 500, progress_interval: 60, vtk_interval: 5000, checkpoint_interval: 5000}
  # Fig. 16: the transport rate over a velocity sweep, ub 0.3, 0.5, 0.8, 1.0, 1.2 m/s
  # (mean_velocity = 0.875 ub): cases case3_Ubar0.2625 ... case3_Ubar1.05.
  case3_sweep:
    extends: case3
    sweep: {fluid.mean_velocity: [0.2625, 0.4375, 0.7, 0.875, 1.05]}
    sweep_label: Ubar
  # Laptop version (REDUCED, never held against the paper's numbers): the whole chain
  # (spin-up, LES over a mobile bed, suspension) in <= 45 min on 2 cores. Reductions:
  # box 120 x 40 x 60 -> 60 x 20 x 8 mm, bed 10 -> 4.5 dp (10,000 grains, not 330,000),
  # mesh 40 x 40 x 6 (LES far coarser than the paper's), kn 200 -> 20 N/m (dt = tc/50 =
  # 7.3e-6 s), 40 DEM steps per exchange, spin-up 2 flow-through times (0.13 s), 0.5 s run.
  case3_laptop:
    extends: case3
    domain: {size: [0.06, 0.02, 0.008], cells: [40, 40, 6]}
    fluid: {mean_velocity: 0.79, spinup: 0.13, ranks: 1}
    particles: {count: 10000, placement: {kind: bed, region: [0, 0.06, 0, 0.02, 0, 0.008]}}
    contact: {stiffness: 20.0}
    dem: {ranks: 1, transport: library}
    coupling: {end_time: 0.5, dem_steps_per_exchange: 40}
    output: {particle_interval: 100, vtk_interval: 1000, checkpoint_interval: 1000}
  # the same with the y mesh graded towards the bed (issue 32: 1 dp cells at the surface
  # starve a bed of its flux): 0.2 mm = 0.4 dp up to 4 mm (the bed's top is at ~2.3 mm),
  # then 30 cells growing 6x to the free-slip top (50 cells in y)
  case3_laptop_graded:
    extends: case3_laptop
    domain: {cells: [40, 50, 6], grading_y: [[0.2, 0.4, 1.0], [0.8, 0.6, 6.0]]}
    coupling: {averaging: {sample: cell}}     # as it was run: the mesh alone changed
  # ... and with the LES that kept 2b's laptop flow turbulent (issue 32; REDUCED): the WALE
  # sub-grid model, the turbulent start and a spin-up of at least 1 s (13 flow-through
  # times), on until the bed stress is steady, at most 2 s; case3_laptop's 0.13 s from
  # Poiseuille left the flow undeveloped (Cf 0.43x Nikuradse, law-of-the-wall deviation
  # 0.95). The 8 mm span is ~380 wall units at Case 3's u_tau (0.047 m/s).
  case3_wale_laptop:
    extends: case3_laptop
    fluid: {les_model: WALE, initial: turbulent, spinup: 1.0, spinup_max: 2.0}

  # The clear-water LES check (issue 10): the spin-up stage alone, LES in an open channel
  # over a frozen bed of two simple cubic layers of grains (roughness ks = dp), at a
  # Reynolds number the laptop can run (ub ~ 0.3 m/s over 19 mm, Re_tau ~ 350), 3 s = 20
  # flow-through times; `les_check` compares it with the rough-wall law of the wall. The
  # coupled run is not part of it (end_time is only a placeholder).
  les_check:
    domain: {size: [0.04, 0.02, 0.02], cells: [32, 48, 24]}
    fluid: {nu: 1.0e-6, mean_velocity: 0.285, turbulence: LES, top: slip, initial: poiseuille,
            perturbation: 0.1, spinup: 3.0, write_interval: 1.0, timestep: 5.0e-4}   # Courant ~0.15
    particles:
      count: 6400
      frozen_layers: 100
      placement: {kind: lattice, region: [0, 0.04, 0, 0.001, 0, 0.02], spacing: 0.0005}
    coupling: {dem_steps_per_exchange: 100, end_time: 0.001, drag: syamlal_obrien, scheme: sedifoam}
    output: {particle_interval: 20, progress_interval: 60}

  # Flow through a fixed bed (frozen simple cubic lattice, eps_s = 0.393) at Re_p ~ 0.1:
  # the driving pressure gradient must be the drag law's (here Ergun) over the bed.
  packed_bed:
    domain: {size: [0.0044, 0.0044, 0.0044], cells: [8, 8, 8]}
    fluid: {mean_velocity: 2.0e-4, top: slip, bottom: slip, write_interval: 0.05}
    particles:
      count: 512
      frozen_layers: 100
      placement: {kind: lattice, region: [0, 0.0044, 0, 0.0044, 0, 0.0044], spacing: 0.00055}
    coupling: {end_time: 0.05, drag: gidaspow, averaging: {weights: cell}}
    output: {particle_interval: 50}
  # A suspension in a box periodic in x, y and z (no walls, no bed): the fluid carries the
  # grains' submerged weight as a mean pressure gradient G (model A: eps_f G on the fluid,
  # Vp G on the grains; model B: G on the fluid), so the mixture's net flux along gravity
  # stays zero while the grains settle through the fluid, which streams up between them.
  periodic_suspension:
    extends: cloud
    domain: {periodic: [true, true, true]}
    particles: {placement: {kind: random, region: [0, 0.008, 0, 0.016, 0, 0.008]}}
    coupling: {end_time: 0.1}
    fluid: {write_interval: 0.05}
  # The same bed with the flow upward through it (CFDEMcoupling's Ergun test: flow along
  # gravity's axis), periodic in all three directions: the same Ergun gradient.
  packed_bed_upward:
    extends: packed_bed
    domain: {periodic: [true, true, true]}
    fluid: {flow_direction: [0, 1, 0]}
