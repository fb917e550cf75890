# planar2 — the smallest useful manipulator: a two-link arm moving in the
# vertical x-z plane (shoulder and elbow both about +y), each joint driven by
# one cylinder on a triangle mounting with independent metering. It is the
# quick example and test case: everything the law needs, nothing more.
#
# Link data match tests/fixtures/urdf/planar2.urdf (upper arm 1.0 m / 20 kg,
# forearm 0.8 m / 12 kg plus a 2 kg tool at its tip, merged here), so
# planar2 and the URDF-based fixture describe the same arm. The joint limits
# are narrower than the URDF's: a triangle-mounted cylinder cannot sweep
# 180° or more (q + φ must stay inside (0°, 180°)).
#
# Sign convention: axis +y, so by the right-hand rule a positive angle turns a
# link that points along +x downwards (q = 0: both links horizontal).
name: planar2
description: Two-link planar hydraulic arm (shoulder, elbow), triangle-mounted cylinders.

control:
  rate: 300 Hz                    # as the paper's rig

gravity: [0, 0, -9.81]

joints:
  - name: shoulder
    kind: revolute
    axis: [0, 1, 0]
    origin: { xyz: [0, 0, 0.5 m] }   # shoulder pin 0.5 m above the base (as the URDF)
    limits: [-55 deg, 55 deg]     # chosen so that a 300 mm stroke covers it with a triangle mounting
    velocity_limit: 1.0 rad/s     # as the URDF
    link:                         # upper arm: uniform 1.0 m rod, 20 kg (as the URDF)
      mass: 20 kg
      com: [0.5 m, 0, 0]
      inertia: { ixx: 0.05 kg*m^2, iyy: 1.6667 kg*m^2, izz: 1.6667 kg*m^2 }   # m·L²/12 = 1.6667

  - name: elbow
    parent: shoulder
    kind: revolute
    axis: [0, 1, 0]
    origin: { xyz: [1.0 m, 0, 0] }   # end of the 1.0 m upper arm
    limits: [0 deg, 110 deg]      # chosen: the forearm folds downwards only; fits a 250 mm stroke
    velocity_limit: 1.2 rad/s     # as the URDF
    link:                         # forearm 0.8 m rod, 12 kg, + 2 kg tool at 0.85 m, merged:
      mass: 14 kg                 # 12 + 2
      com: [0.4643 m, 0, 0]       # (12·0.4 + 2·0.85)/14
      inertia:                    # parallel-axis sum about the merged COM
        ixx: 0.022 kg*m^2         # 0.02 + 0.002
        iyy: 0.990 kg*m^2         # 0.64 + 12·0.0643² + 0.003 + 2·0.3857²
        izz: 0.990 kg*m^2

cylinders:
  - joint: shoulder
    bore: 40 mm                   # datasheet class: 40/22 mill-type cylinder
    rod: 22 mm
    stroke: 300 mm
    retracted_length: 503 mm      # = stroke + 203 mm dead length (clevises, piston, gland)
    dead_volume: { head: 0.08 L, rod: 0.07 L }   # ~0.5 m of 3/8" hose + block + end volume
    # Base pivot on the pedestal 0.17 m from the shoulder pin, rod pivot on the
    # upper arm 0.67 m out, φ = 76°: q + φ = 21° … 131°, x = 514.9 … 792.0 mm,
    # y = 11.9 … 289.0 mm (≈ 11.5 mm margin at both ends), J_h = 0.079 … 0.170 m/rad.
    mounting: { triangle: { a: 0.17 m, b: 0.67 m, phi: 76 deg } }
    leakage: 1e-13 m^3/(s*Pa)     # textbook order for a sealed piston

  - joint: elbow
    bore: 32 mm                   # datasheet class: 32/18
    rod: 18 mm
    stroke: 250 mm
    retracted_length: 380 mm      # = stroke + 130 mm dead length
    dead_volume: { head: 0.07 L, rod: 0.06 L }   # hose along the upper arm
    # Base pivot on the upper arm 0.49 m from the elbow pin, rod pivot on the
    # forearm 0.145 m from it, φ = 40°: q + φ = 40° … 150°, x = 390.2 … 619.8 mm,
    # y = 10.2 … 239.8 mm (10.2 mm margin at both ends), J_h = 0.057 … 0.145 m/rad.
    mounting: { triangle: { a: 0.49 m, b: 0.145 m, phi: 40 deg } }
    leakage: 1e-13 m^3/(s*Pa)

hydraulics:
  supply: { constant_pressure: 10 MPa }   # as the paper's rig
  tank: 0.2 MPa                  # return filter back pressure
  bulk_modulus: 0.8 GPa          # effective β of mineral oil with hoses (textbook 0.7–1.0 GPa)
  valves:
    rated_flow: 12 L/min         # datasheet class: NG6 proportional valve, 12 L/min at 35 bar
    rated_drop: 35 bar
    bandwidth: 60 Hz             # datasheet class: NG6 proportional valve
    damping: 0.7

# Coulomb + viscous friction in joint space: seal friction of a 40 mm
# (32 mm) cylinder, ~250 N (~180 N) Coulomb and ~3e3 N·s/m (~2e3 N·s/m)
# viscous, mapped with J_h (forces) and J_h² (viscous) at mid-range leverage
# (≈ 0.13 and 0.10 m/rad).
friction:
  shoulder:
    coulomb_viscous: { coulomb: 32 N*m, viscous: 50 N*m*s/rad, smoothing_velocity: 0.01 rad/s }
  elbow:
    coulomb_viscous: { coulomb: 18 N*m, viscous: 20 N*m*s/rad, smoothing_velocity: 0.01 rad/s }

sensors:
  encoder_noise: 1e-4 rad         # as the paper's rig

uncertainty:
  joints:
    shoulder:
      coulomb: { min: 10 N*m, max: 80 N*m }                   # 0.3×–2.5× nominal
      viscous: { min: 15 N*m*s/rad, max: 125 N*m*s/rad }
      disturbance: { min: -100 N*m, nominal: 0 N*m, max: 100 N*m }   # ≈ 1/3 of the 300 N·m gravity torque
      delta_force: 15 N*m
    elbow:
      coulomb: { min: 5 N*m, max: 45 N*m }
      viscous: { min: 6 N*m*s/rad, max: 50 N*m*s/rad }
      disturbance: { min: -40 N*m, nominal: 0 N*m, max: 40 N*m }     # ≈ 2/3 of the 64 N·m gravity torque
      delta_force: 8 N*m
  plant:
    payload: { joint: elbow, mass: 3 kg, com: [0.8 m, 0, 0] }   # an unmodelled 3 kg at the tool
    friction_scale: 1.2           # seals 20 % stiffer than identified

controller:
  variant: c2_coulomb_viscous     # the paper's C2 law: matches the friction model given here
  # Gains: none are given here. DESIGN §6.8's rule (core/src/arc/design.rs;
  # `hydrac check` prints every designed gain with the dead times, inertia and
  # stiffness it came from) designs them for the 1-period latency, and the
  # joint_gains below are `hydrac tune`'s refinement of the rule over set1/set2
  # on the true plant and two drawn plants; each value's comment gives its
  # start (the rule's value) and the factor the tuner applied.
  joint_gains:                    # hydrac tune: cost 1.001 → 0.375 (140 evaluations)
    shoulder:
      k1: 2.7686e1 1/s                        # start 1.259e1 × 2.20
      k2: 7.5829e2 N*m*s/rad                  # start 6.072e2 × 1.25
      k2s: 1.8957e2 N*m*s/rad                 # start 1.518e2 × 1.25
      k_force: 3.7024e1 1/s                   # start 1.721e1 × 2.15
      k_pressure: 3.4429e1 1/s                # start 3.443e1, kept
      gamma1: 0.0000e0                        # start 0.000e0, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 1.5957e4                   # start 7.646e3 × 2.09
      gamma_pressure: 2.9634e2                # start 2.963e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 3.6568e6               # start 4.769e6 × 0.77
      k_integral: 1.9163e2                    # start 3.964e1 × 4.83
    elbow:
      k1: 3.6689e1 1/s                        # start 1.702e1 × 2.16
      k2: 3.7080e1 N*m*s/rad                  # start 8.732e1 × 0.42
      k2s: 9.2700e0 N*m*s/rad                 # start 2.183e1 × 0.42
      k_force: 8.2637e0 1/s                   # start 1.721e1 × 0.48
      k_pressure: 3.4429e1 1/s                # start 3.443e1, kept
      gamma1: 0.0000e0                        # start 0.000e0, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 1.7251e3                   # start 1.486e3 × 1.16
      gamma_pressure: 2.9634e2                # start 2.963e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 3.6347e6               # start 2.797e6 × 1.30
      k_integral: 3.3653e2                    # start 7.242e1 × 4.65
  offside_pressure: 1.5 MPa       # p_c between tank (0.2 MPa) and supply (10 MPa)
  mode_hysteresis: 200 N          # ≈ 35–55 % of F0 = (A_i − A_o)·p_c = 380 N (shoulder), 254 N (elbow)
  velocity_estimator:
    bandwidth: 25 Hz              # as rig4
  adaptation:
    parameters: [coulomb, viscous, disturbance]
    initial_covariance: 10
    forgetting: 0.998             # ≈ 1.7 s memory at 300 Hz
    covariance_bound: 1000
    regressor_filter: 10 Hz

experiments:
  set1:
    description: Both joints point-to-point, back and forth, at the same time.
    duration: 20 s
    joints:
      shoulder:
        point_to_point: { from: -0.5 rad, to: 0.5 rad, v_max: 0.4 rad/s, a_max: 0.8 rad/s^2, dwell: 1 s }
      elbow:
        point_to_point: { from: 0.4 rad, to: 1.4 rad, v_max: 0.5 rad/s, a_max: 1.0 rad/s^2, dwell: 1 s }

