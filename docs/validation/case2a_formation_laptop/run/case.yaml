name: case2a_formation_laptop
template: box
regime: small dune
gravity:
- 0.0
- -9.81
- 0.0
domain:
  size:
  - 0.078
  - 0.0384
  - 0.003
  cells:
  - 44
  - 72
  - 2
  grading_y:
  - - 0.1666667
    - 0.4444444
    - 1.0
  - - 0.4166667
    - 0.2777778
    - 6.0
  - - 0.4166666
    - 0.2777778
    - 0.1666667
  periodic:
  - true
  - false
  - true
  bed_cells_check: true
fluid:
  nu: 1.8e-05
  rho: 1000.0
  timestep: auto
  turbulence: laminar
  les_model: kEqn
  mean_velocity: 0.39375
  flow_direction:
  - 1.0
  - 0.0
  - 0.0
  top: wall
  bottom: wall
  initial: poiseuille
  perturbation: 0.0
  spinup: 0.0
  spinup_max: 0.0
  write_interval: 1.0
  ranks: 1
  correctors: 2
  momentum_predictor: true
  p_tolerance: 1.0e-08
particles:
  diameter: 0.0005
  density: 2500.0
  count: 7500
  placement:
    kind: bed
    position: null
    region:
    - 0.0
    - 0.078
    - 0.0
    - 0.012
    - 0.0
    - 0.003
    seed: 12345
    spacing: null
    settle_speed: 0.002
    settle_max_steps: 400000
    bed_shape: null
  frozen_layers: 3
contact:
  stiffness: 20.0
  restitution: 0.3
  friction: 0.4
dem:
  timestep: auto
  transport: library
  ranks: 1
coupling:
  scheme: implicit_b
  dem_steps_per_exchange: 30
  end_time: 40.0
  model: B
  drag: syamlal_obrien
  forces:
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
    sample: cell
  fluid_drag: implicit
  driving_gradient: uniform
  order: sequential
  eps_s_max: 0.65
  timeout: 600.0
output:
  particle_interval: 16000
  bed_interval: 800
  vtk_interval: 0
  checkpoint_interval: 8000
  progress_interval: 60.0
