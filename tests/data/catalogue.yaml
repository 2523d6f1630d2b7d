# The tests' own catalogue (test_config.py, test_input_checks.py, test_catalogue_fuzz.py):
# small cases that between them use every part of a catalogue (defaults, extends,
# a scheme named by a base and by an entry, placements single / random / bed / lattice,
# a shaped bed, a periodic box, a sweep). The users' catalogue is config/cases.yaml.
defaults:
  fluid: {rho: 1000.0, nu: 1.0e-6, timestep: 1.0e-4, turbulence: laminar}
  particles: {diameter: 5.0e-4, density: 2500.0}
  contact: {stiffness: 20.0, restitution: 0.3, friction: 0.4}
  dem: {timestep: 5.0e-6, transport: library}
  coupling: {dem_steps_per_exchange: 20, drag: schiller_naumann,
             forces: [pressure_gradient, buoyancy]}

cases:
  # one glass bead settling in still water
  settling:
    domain: {size: [0.016, 0.048, 0.016], cells: [8, 24, 8]}
    particles: {count: 1, placement: {kind: single, position: [0.009, 0.0445, 0.009]}}
    coupling: {end_time: 0.45, averaging: {weights: cell}}
    fluid: {write_interval: 0.05}
    output: {particle_interval: 10}

  # a small cloud settling onto the bottom wall
  cloud:
    domain: {size: [0.008, 0.016, 0.008], cells: [4, 8, 4]}
    particles: {count: 60, placement: {kind: random, region: [0, 0.008, 0.006, 0.014, 0, 0.008]}}
    dem: {timestep: 4.0e-6}
    coupling: {end_time: 0.3, dem_steps_per_exchange: 25}
    output: {particle_interval: 5}

  # a small Case 1: a settled bed under a laminar channel flow, its scheme named by the base
  _case1:
    regime: flat bed in motion
    domain: {size: [0.004, 0.016, 0.002], cells: [4, 50, 2]}
    fluid: {nu: 5.0e-6, timestep: auto, initial: poiseuille}
    particles:
      count: 560
      frozen_layers: 3
      placement: {kind: bed, region: [0, 0.004, 0, 0.024, 0, 0.002]}
    dem: {timestep: auto}
    coupling: {scheme: sedifoam_confined, end_time: 0.03, dem_steps_per_exchange: 10, drag: syamlal_obrien}
    output: {particle_interval: 20, progress_interval: 10}
  case1a: {extends: _case1, fluid: {mean_velocity: 0.1171875}}
  # an entry naming another scheme than the one of the base it extends
  case1a_sedifoam: {extends: case1a, coupling: {scheme: sedifoam}}
  # a dune carved into the settled bed
  seeded:
    extends: case1a
    domain: {size: [0.012, 0.010, 0.002], cells: [12, 20, 2]}
    particles:
      count: 1300
      frozen_layers: 2
      placement:
        kind: bed
        region: [0, 0.012, 0, 0.02, 0, 0.002]
        bed_shape: {kind: dune, height: 0.002, wavelength: 0.012, lee_angle: 30.0}
    coupling: {averaging: {sample: trilinear}}    # its 1 dp cells at the bed (the input check)

  # flow through a fixed bed (a frozen simple cubic lattice)
  packed_bed:
    domain: {size: [0.0044, 0.0044, 0.0044], cells: [8, 8, 8]}
    fluid: {mean_velocity: 2.0e-4, top: slip, bottom: slip, write_interval: 0.05}
    particles:
      count: 512
      frozen_layers: 100
      placement: {kind: lattice, region: [0, 0.0044, 0, 0.0044, 0, 0.0044], spacing: 0.00055}
    coupling: {end_time: 0.05, drag: gidaspow, averaging: {weights: cell}}
    output: {particle_interval: 50}
  # a suspension in a box periodic in x, y and z
  periodic_suspension:
    extends: cloud
    domain: {periodic: [true, true, true]}
    particles: {placement: {kind: random, region: [0, 0.008, 0, 0.016, 0, 0.008]}}
    coupling: {end_time: 0.1}
    fluid: {write_interval: 0.05}

  # a series over one key: cases series_N5 and series_N10
  series:
    extends: case1a
    sweep: {coupling.dem_steps_per_exchange: [5, 10]}
    sweep_label: N
