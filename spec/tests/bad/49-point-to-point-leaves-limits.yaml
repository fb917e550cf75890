# concern: point_to_point target beyond the upper limit
# expect: 117:44
# base: a small, complete, valid two-joint arm; the corpus in tests/bad mutates it.
name: base2
description: Two revolute joints on triangle mountings, the corpus baseline.
control:
  rate: 300 Hz
gravity: [0, 0, -9.81]
joints:
  - name: shoulder
    kind: revolute
    axis: [0, 1, 0]
    origin: { xyz: [0, 0, 0.5 m], rpy: [0, 0, 0] }
    limits: [-20 deg, 60 deg]
    velocity_limit: 1 rad/s
    link:
      mass: 20 kg
      com: [0.5 m, 0, 0]
      inertia:
        ixx: 0.05 kg*m^2
        iyy: 1.6 kg*m^2
        izz: 1.6 kg*m^2
  - name: elbow
    parent: shoulder
    kind: revolute
    axis: [0, 1, 0]
    origin: { xyz: [1.0 m, 0, 0] }
    limits: [-20 deg, 60 deg]
    link:
      mass: 12 kg
      com: [0.4 m, 0, 0]
      inertia:
        ixx: 0.03 kg*m^2
        iyy: 0.64 kg*m^2
        izz: 0.64 kg*m^2
cylinders:
  - joint: shoulder
    bore: 50 mm
    rod: 28 mm
    stroke: 330 mm
    retracted_length: 430 mm
    dead_volume: { head: 0.1 L, rod: 0.1 L }
    mounting: { triangle: { a: 0.5 m, b: 0.3 m, phi: 80 deg } }
    leakage: 1e-13 m^3/(s*Pa)
  - joint: elbow
    bore: 50 mm
    rod: 28 mm
    stroke: 330 mm
    retracted_length: 430 mm
    dead_volume: { head: 0.1 L, rod: 0.1 L }
    mounting: { triangle: { a: 0.5 m, b: 0.3 m, phi: 80 deg } }
hydraulics:
  supply: { constant_pressure: 10 MPa }
  tank: 0.2 MPa
  bulk_modulus: 0.8 GPa
  valves:
    rated_flow: 25 L/min
    rated_drop: 35 bar
    bandwidth: 60 Hz
    damping: 0.7
friction:
  shoulder:
    lugre:
      sigma0: 4e4 N*m/rad
      sigma1: 250 N*m*s/rad
      sigma2: 100 N*m*s/rad
      static: 90 N*m
      coulomb: 65 N*m
      stribeck: 0.02 rad/s
  elbow:
    lugre:
      sigma0: 2e4 N*m/rad
      sigma1: 120 N*m*s/rad
      sigma2: 50 N*m*s/rad
      static: 45 N*m
      coulomb: 32 N*m
      stribeck: 0.02 rad/s
uncertainty:
  joints:
    shoulder:
      sigma0: { min: 1.6e4 N*m/rad, max: 1e5 N*m/rad }
      disturbance: { min: -200 N*m, nominal: 0 N*m, max: 200 N*m }
      delta_force: 20 N*m
    elbow:
      sigma0: { min: 8e3 N*m/rad, max: 5e4 N*m/rad }
      disturbance: { min: -100 N*m, max: 100 N*m }
controller:
  variant: c1_lugre
  gains:
    k1: 20 1/s
    k2: 500 N*m*s/rad
    k2s: 100 N*m*s/rad
    k_force: 100 1/s
    k_pressure: 50 1/s
    gamma1: 0.1
    gamma2: 0.1
    gamma_force: 400
    gamma_pressure: 500
    gamma_mismatch: 1500
    coupling_weight: 1e4
  offside_pressure: 1.5 MPa
  mode_hysteresis: 300 N
  velocity_estimator:
    bandwidth: 25 Hz
    damping: 0.9
  adaptation:
    parameters: [sigma0, disturbance]
    initial_covariance: 10
    forgetting: 0.998
    covariance_bound: 1000
    regressor_filter: 10 Hz
experiments:
  ptp:
    duration: 20 s
    joints:
      shoulder:
        point_to_point: { from: 0 rad, to: 1.2 rad, v_max: 0.3 rad/s, a_max: 0.6 rad/s^2 }
      elbow:
        point_to_point: { from: 0.1 rad, to: 0.6 rad, v_max: 0.2 rad/s, a_max: 0.5 rad/s^2 }
  wave:
    duration: 20 s
    joints:
      shoulder:
        sine: { center: 0.5 rad, amplitude: 20 deg, omega: 1.0 rad/s }
      elbow:
        sine: { center: 0.3 rad, amplitude: 10 deg, omega: 1.5 rad/s, ramp_in: 3 s }
rig:
  interface: can0
  sensor_timeout: 10 ms
  limits:
    max_pressure: 14 MPa
    joint_margin: 2 deg
  fault_reaction: close_valves
  frames:
    - name: operator_status
      id: 0x050
      dlc: 1
      direction: rx
      signals:
        - { binds: operator.stop, start_bit: 0, length: 1 }
    - name: shoulder_sensors
      id: 0x181
      direction: rx
      signals:
        - { binds: shoulder.position, start_bit: 0, length: 32, signed: true, scale: 1e-6 }
        - { binds: shoulder.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: shoulder.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: elbow_sensors
      id: 0x182
      direction: rx
      signals:
        - { binds: elbow.position, start_bit: 0, length: 32, signed: true, scale: 1e-6 }
        - { binds: elbow.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: elbow.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: valves
      id: 0x201
      direction: tx
      signals:
        - { binds: shoulder.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.0518e-5 }
        - { binds: shoulder.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.0518e-5 }
        - { binds: elbow.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.0518e-5 }
        - { binds: elbow.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.0518e-5 }
