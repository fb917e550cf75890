# crane2_joint_friction — crane2.yaml with the cylinder friction converted by
# hand to joint space at mid-range leverage (what a joint-space-only language
# made the engineer do). Everything else is crane2's. Compare:
#   hydrac compare docs/examples/crane2_joint_friction.yaml --plant docs/examples/crane2.yaml
# runs this spec's controllers on crane2's plant (the true cylinder friction).
#
# crane2 — a two-boom loader crane (lift and fold), friction given per cylinder.
#
# A knuckle-boom crane's cylinders work over a wide angle: the lift cylinder's
# lever J_h = dx/dq changes about 2× between the lowered and the raised boom.
# Seal and guide friction is a property of the cylinder and is measured in
# newtons at the rod, so it is given under each cylinder (`friction:` in
# cylinder units) and hydrac maps it to the joint through J_h(q): the joint
# sees J_h(q)·F_f(J_h(q)·q̇). docs/examples/crane2_joint_friction.yaml is the
# same crane with the friction converted by hand to joint space at mid-range
# leverage, the approximation this replaces (see docs/simulation.md).
#
# Values: datasheet class for the cylinders and valves, "chosen" elsewhere.
name: crane2_joint_friction
description: >-
  crane2 with its cylinder friction approximated in joint space at mid-range
  leverage, 16 MPa constant supply, 300 Hz control.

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

hydraulics:
  supply: { constant_pressure: 16 MPa }
  tank: 0.3 MPa
  bulk_modulus: 0.8 GPa
  valves:
    rated_flow: 40 L/min          # datasheet class: NG10 proportional valve
    rated_drop: 35 bar
    bandwidth: 40 Hz
    damping: 0.7

friction:                         # converted by hand at mid-range leverage (lift 25°, fold −75°)
  lift:                            # J_h(25°) = 298.0 mm/rad
    lugre:
      sigma0: 1.776e+05 N*m/rad     # σ0·J_h²
      sigma1: 1776 N*m*s/rad   # σ1·J_h²
      sigma2: 355.2 N*m*s/rad   # σ2·J_h²
      static: 327.8 N*m           # F_s·J_h
      coulomb: 238.4 N*m         # F_c·J_h
      stribeck: 0.01342 rad/s     # v_s/J_h
  fold:                            # J_h(−75°) = 240.7 mm/rad
    lugre:
      sigma0: 8.689e+04 N*m/rad     # σ0·J_h²
      sigma1: 868.9 N*m*s/rad   # σ1·J_h²
      sigma2: 173.8 N*m*s/rad   # σ2·J_h²
      static: 180.5 N*m           # F_s·J_h
      coulomb: 132.4 N*m         # F_c·J_h
      stribeck: 0.01662 rad/s     # v_s/J_h

sensors:
  encoder_noise: 1e-4 rad

uncertainty:
  joints:
    lift:
      sigma0: { min: 8.879e+04 N*m/rad, max: 3.552e+05 N*m/rad }   # crane2's boxes × J_h²
      sigma1: { min: 887.9 N*m*s/rad, max: 3552 N*m*s/rad }
      sigma2: { min: 177.6 N*m*s/rad, max: 710.3 N*m*s/rad }
      disturbance: { min: -1500 N*m, nominal: 0 N*m, max: 1500 N*m }
      delta_force: 150 N*m
    fold:
      sigma0: { min: 4.344e+04 N*m/rad, max: 1.738e+05 N*m/rad }
      sigma1: { min: 434.4 N*m*s/rad, max: 1738 N*m*s/rad }
      sigma2: { min: 86.89 N*m*s/rad, max: 347.6 N*m*s/rad }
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
  ptp:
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
