name: case2b_span48_wale_laptop
template: box
regime: vortex dune
gravity:
- 0.0
- -9.81
- 0.0
domain:
  size:
  - 0.039
  - 0.0167
  - 0.024
  cells:
  - 30
  - 40
  - 24
  grading_y:
  - - 1.0
    - 1.0
    - 1.0
  periodic:
  - true
  - false
  - true
  bed_cells_check: true
fluid:
  nu: 1.5e-06
  rho: 1000.0
  timestep: auto
  turbulence: LES
  les_model: WALE
  mean_velocity: 0.29192
  flow_direction:
  - 1.0
  - 0.0
  - 0.0
  top: slip
  bottom: wall
  initial: turbulent
  precursor: null
  perturbation: 0.1
  spinup: 1.0
  spinup_max: 0.0
  write_interval: 1.0
  ranks: 1
  correctors: 2
  momentum_predictor: true
  p_tolerance: 1.0e-08
particles:
  diameter: 0.0005
  density: 2500.0
  count: 30000
  placement:
    kind: bed
    position: null
    region:
    - 0.0
    - 0.039
    - 0.0
    - 0.01
    - 0.0
    - 0.024
    seed: 12345
    spacing: null
    settle_speed: 0.002
    settle_max_steps: 400000
    bed_shape: null
  frozen_layers: 2
contact:
  stiffness: 20.0
  restitution: 0.3
  friction: 0.4
dem:
  timestep: auto
  transport: library
  ranks: 1
coupling:
  scheme: sedifoam_confined
  dem_steps_per_exchange: 50
  end_time: 5.0
  model: A
  drag: syamlal_obrien
  forces:
  - pressure_gradient
  - buoyancy
  - lift
  averaging:
    weights: trilinear
    smoothing: diffusion
    bandwidth:
    - 2.0
    - 1.4142135623730951
    - 2.0
    steps: 3
    confine: true
    sample: trilinear
  fluid_drag: explicit
  driving_gradient: uniform
  order: sequential
  eps_s_max: 0.65
  timeout: 600.0
output:
  particle_interval: 100
  bed_interval: 0
  vtk_interval: 1000
  checkpoint_interval: 1000
  progress_interval: 60.0
