# concern: the σ0 box of a joint whose friction sits at its cylinder is written in N·m/rad: boxes take the friction's units
# expect: 92:22
name: crane2
description: >-
  Two-boom loader crane (lift, fold), triangle-mounted cylinders with LuGre
  seal friction given per cylinder, 16 MPa constant supply, 300 Hz control.

control:
  rate: 300 Hz

gravity: [0, 0, -9.81]

joints:
  - name: lift
    kind: revolute
    axis: [0, -1, 0]              # positive q raises the main boom
    origin: { xyz: [0, 0, 1.0 m] }   # boom foot on a 1 m column
    limits: [-15 deg, 65 deg]     # chosen: a loader crane's lift range
    velocity_limit: 0.5 rad/s
    link:                         # 2.0 m main boom, box section
      mass: 120 kg
      com: [0.9 m, 0, 0.05 m]
      inertia: { ixx: 1.0 kg*m^2, iyy: 41.0 kg*m^2, izz: 41.0 kg*m^2 }   # m·L²/12 ≈ 40

  - name: fold
    parent: lift
    kind: revolute
    axis: [0, -1, 0]              # positive q unfolds the jib upwards
    origin: { xyz: [2.0 m, 0, 0] }
    limits: [-120 deg, -30 deg]   # chosen: the jib hangs below the boom line
    velocity_limit: 0.6 rad/s
    link:                         # 1.5 m jib with a 40 kg hook load merged at its tip
      mass: 100 kg                # 60 kg jib + 40 kg load
      com: [1.05 m, 0, 0]         # (60·0.75 + 40·1.5)/100
      inertia: { ixx: 0.5 kg*m^2, iyy: 24.8 kg*m^2, izz: 24.8 kg*m^2 }   # 60·1.5²/12 + parallel axes

cylinders:
  - joint: lift
    bore: 80 mm                   # datasheet class: 80/45 mill-type cylinder
    rod: 45 mm
    stroke: 400 mm
    retracted_length: 515 mm      # = stroke + 115 mm dead length
    dead_volume: { head: 0.25 L, rod: 0.20 L }
    # q + φ = 20° … 100°: x = 527 … 902 mm, piston 12 … 387 mm (12 / 13 mm margins),
    # J_h = 0.156 … 0.301 m/rad: the leverage changes 1.9× over the lift range.
    mounting: { triangle: { a: 0.301 m, b: 0.80 m, phi: 35 deg } }
    leakage: 1e-13 m^3/(s*Pa)
    friction:                     # seals and guides, measured at the rod
      lugre:
        sigma0: 2e6 N/m           # bristle stiffness
        sigma1: 2e4 N*s/m
        sigma2: 4e3 N*s/m         # viscous
        static: 1100 N            # breakaway
        coulomb: 800 N
        stribeck: 4 mm/s

  - joint: fold
    bore: 63 mm                   # datasheet class: 63/35
    rod: 35 mm
    stroke: 350 mm
    retracted_length: 472 mm      # = stroke + 122 mm dead length
    dead_volume: { head: 0.25 L, rod: 0.20 L }   # hoses along the main boom
    # q + φ = 10° … 100°: J_h = 0.065 … 0.250 m/rad (3.8×; the folded jib works
    # close to the cylinder's dead point).
    mounting: { triangle: { a: 0.728 m, b: 0.25 m, phi: 130 deg } }
    leakage: 1e-13 m^3/(s*Pa)
    friction:
      lugre:
        sigma0: 1.5e6 N/m
        sigma1: 1.5e4 N*s/m
        sigma2: 3e3 N*s/m
        static: 750 N
        coulomb: 550 N
        stribeck: 4 mm/s

hydraulics:
  supply: { constant_pressure: 16 MPa }
  tank: 0.3 MPa
  bulk_modulus: 0.8 GPa
  valves:
    rated_flow: 40 L/min          # datasheet class: NG10 proportional valve
    rated_drop: 35 bar
    bandwidth: 40 Hz
    damping: 0.7

sensors:
  encoder_noise: 1e-4 rad

uncertainty:
  joints:
    lift:
      sigma0: { min: 9e4 N*m/rad, max: 3.6e5 N*m/rad }          # (in cylinder units, like the friction)
      sigma1: { min: 1e4 N*s/m, max: 4e4 N*s/m }
      sigma2: { min: 2e3 N*s/m, max: 8e3 N*s/m }
      disturbance: { min: -1500 N*m, nominal: 0 N*m, max: 1500 N*m }
      delta_force: 150 N*m
    fold:
      sigma0: { min: 0.75e6 N/m, max: 3e6 N/m }
      sigma1: { min: 0.75e4 N*s/m, max: 3e4 N*s/m }
      sigma2: { min: 1.5e3 N*s/m, max: 6e3 N*s/m }
      disturbance: { min: -800 N*m, nominal: 0 N*m, max: 800 N*m }
      delta_force: 80 N*m
  plant:
    friction_scale: 1.2           # seals 20 % stiffer than identified

controller:
  variant: c1_lugre
  offside_pressure: 2 MPa
  mode_hysteresis: 400 N
  velocity_estimator:
    bandwidth: 25 Hz
  adaptation:
    parameters: [sigma0, sigma2, disturbance]
    initial_covariance: 10
    forgetting: 0.998
    covariance_bound: 1000
    regressor_filter: 10 Hz

experiments:
  lift:
    description: Raise and lower the main boom over most of its range while the jib folds.
    duration: 20 s
    joints:
      lift:
        point_to_point: { from: -5 deg, to: 55 deg, v_max: 0.25 rad/s, a_max: 0.5 rad/s^2, dwell: 1 s }
      fold:
        point_to_point: { from: -110 deg, to: -45 deg, v_max: 0.3 rad/s, a_max: 0.6 rad/s^2, dwell: 1 s }
  slow:
    description: >-
      Slow sines over most of the range: friction-dominated, with reversals
      at both ends, where the leverage differs most from mid-range.
    duration: 30 s
    joints:
      lift:
        sine: { center: 25 deg, amplitude: 35 deg, omega: 0.4 rad/s, ramp_in: 3 s }     # −10° … 60°, peak 0.24 rad/s
      fold:
        sine: { center: -75 deg, amplitude: 40 deg, omega: 0.5 rad/s, ramp_in: 3 s }    # −115° … −35°, peak 0.35 rad/s
