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

  # Overhead benchmark: Case-1a-sized (9,341 grains, 16 x 100 x 4 cells).
  bench_overhead:
    domain: {size: [0.016, 0.016, 0.008], cells: [16, 100, 4]}
    particles: {count: 9341, placement: {kind: random, region: [0, 0.016, 0.0, 0.0145, 0, 0.008]}}
    dem: {timestep: 5.0e-6}
    coupling: {end_time: 0.03, dem_steps_per_exchange: 20}   # default trilinear weights
    output: {particle_interval: 100, progress_interval: 10}

  # ---- Case 1, "flat bed in motion" (paper Tables 1-2; SediFoam's BL24 input) ----
  # Entries starting with "_" are bases, not cases. Ubar = Re nu / Ly (meanVelocityForce
  # holds the domain average of U; the bed carries almost no flux).
  _case1:
    domain: {size: [0.016, 0.016, 0.008], cells: [16, 100, 4]}
    fluid: {nu: 5.0e-6, timestep: auto, initial: poiseuille, write_interval: 0.1}
    particles:
      count: 9341
      frozen_layers: 3
      placement: {kind: bed, region: [0, 0.016, 0, 0.024, 0, 0.008]}
    dem: {timestep: auto}
    coupling:
      end_time: 3.0
      dem_steps_per_exchange: 20
      drag: syamlal_obrien
      # = coupling.scheme: sedifoam, the authors' BL24 treatment: explicit smoothed fluid
      # drag, model A with -Vp grad p, lift, the grain's cell velocity, sigma = 1.41,
      # 1.0, 1.41 dp. In 1b it gives the regression's flux (1.00x) and moves 3 % with Ny
      # doubled and 2 % with half the exchange interval; the `sedflow` scheme (implicit
      # drag, sphere kernel, no drag in clear fluid at all) gives 0.25x / 0.48x in 1b / 1d
      # at 3 s (docs/validation/README.md, "Sensitivity").
      model: A
      forces: [pressure_gradient, buoyancy, lift]
      fluid_drag: explicit
      averaging: {weights: trilinear, smoothing: diffusion, bandwidth: [2.0, 1.4142135623730951, 2.0],
                  steps: 3, sample: cell}
    output: {particle_interval: 200, progress_interval: 30, vtk_interval: 1000, checkpoint_interval: 2000}
  case1a: {extends: _case1, fluid: {mean_velocity: 0.1171875}}   # Re 375, Ly 32 dp
  case1b: {extends: _case1, fluid: {mean_velocity: 0.234375}}    # Re 750
  case1c: {extends: _case1, fluid: {mean_velocity: 0.3515625}}   # Re 1125
  case1d: {extends: _case1, fluid: {mean_velocity: 0.46875}}     # Re 1500
  case1e: {extends: _case1, domain: {size: [0.016, 0.014, 0.008]}, fluid: {mean_velocity: 0.0892857}}  # Re 250, Ly 28 dp
  case1f: {extends: _case1, domain: {size: [0.016, 0.014, 0.008]}, fluid: {mean_velocity: 0.1785714}}  # Re 500
  case1g: {extends: _case1, domain: {size: [0.016, 0.012, 0.008]}, fluid: {mean_velocity: 0.075}}      # Re 180, Ly 24 dp

  # Case 1a "as SediFoam": the authors' BL24 scheme (one key) on their graded mesh,
  # 20 cells over 0-8 mm shrinking 10x towards the bed, 40 + 40 uniform above.
  case1a_sedifoam:
    extends: case1a
    domain: {grading_y: [[0.5, 0.2, 0.1], [0.25, 0.4, 1.0], [0.25, 0.4, 1.0]]}
    coupling: {scheme: sedifoam}

  # A tiny Case 1 for CI: a few hundred grains, a few hundred exchanges, whole pipeline.
  case1a_smoke:
    extends: case1a
    domain: {size: [0.004, 0.016, 0.002], cells: [4, 50, 2]}
    particles: {count: 560, placement: {kind: bed, region: [0, 0.004, 0, 0.024, 0, 0.002]}}
    coupling: {end_time: 0.03}
    output: {particle_interval: 20, progress_interval: 10, vtk_interval: 100}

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
