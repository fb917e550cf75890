# concern: `urdf.joints` names a joint the URDF does not have (`elbo` for `elbow`)
# expect: 28:5
# planar2_urdf — the planar2 arm with its kinematic tree and link inertias read
# from planar2.urdf (next to this file) instead of a `joints` list; every
# other section refers to the URDF's joint names `shoulder` and `elbow`.
#
# Same arm, hydraulics, friction model, controller and experiment as
# spec/manipulators/planar2.yaml, with one necessary difference: the URDF's
# limits (shoulder ±90°, elbow ±143.2°, i.e. 180° and 286° of travel) cannot
# be swept by a triangle-mounted cylinder (q + φ must stay inside (0°, 180°)),
# so both joints here are driven through rack-and-pinion rotary actuators
# (x = x0 + r·q, any range). Friction and gains are rescaled to the smaller
# constant leverage. The URDF's fixed `tool` link is merged into the forearm
# by hydrac (14 kg, COM 0.464 m), as planar2.yaml does by hand.
#
# Sign convention (from the URDF): both axes +y; q = 0 has both links along +x.
name: planar2_urdf
description: Two-link planar hydraulic arm read from planar2.urdf, rack-and-pinion actuators.

control:
  rate: 300 Hz                    # as the paper's rig

gravity: [0, 0, -9.81]

urdf:
  file: ../fixtures/urdf/planar2.urdf
  joints:
    elbo: { limits: [-90 deg, 90 deg] }

cylinders:
  - joint: shoulder
    bore: 40 mm                   # datasheet class: 40/22, as planar2
    rod: 22 mm
    stroke: 280 mm
    dead_volume: { head: 0.08 L, rod: 0.07 L }   # ~0.5 m of 3/8" hose + block + end volume
    # Rack-and-pinion rotary actuator, pitch radius 80 mm. retracted_length is
    # omitted (0), so x is the piston position: y = 0.14 + 0.08·q = 14.3 … 265.7 mm
    # over [-π/2, π/2] (14.3 mm margin at both ends of the 280 mm stroke);
    # J_h = 0.08 m/rad. Holding torque 8.5 kN · 0.08 m = 680 N·m > 300 N·m gravity.
    mounting: { rack_pinion: { radius: 0.08 m, x0: 0.14 m } }
    leakage: 1e-13 m^3/(s*Pa)     # textbook order for a sealed piston

  - joint: elbow
    bore: 32 mm                   # datasheet class: 32/18, as planar2
    rod: 18 mm
    stroke: 280 mm
    dead_volume: { head: 0.07 L, rod: 0.06 L }   # hose along the upper arm
    # Rack and pinion, pitch radius 50 mm: y = 0.14 + 0.05·q = 15 … 265 mm over
    # [-2.5, 2.5] rad (15 mm margin at both ends); J_h = 0.05 m/rad.
    # Holding torque 5.3 kN · 0.05 m = 265 N·m > 64 N·m gravity.
    mounting: { rack_pinion: { radius: 0.05 m, x0: 0.14 m } }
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
# viscous, plus rack-and-pinion tooth friction (~+20 %), mapped with the
# pitch radius r (forces) and r² (viscous), r = 0.08 and 0.05 m.
friction:
  shoulder:
    coulomb_viscous: { coulomb: 24 N*m, viscous: 20 N*m*s/rad, smoothing_velocity: 0.01 rad/s }   # 300 N · 0.08; 3.1e3 · 0.08²
  elbow:
    coulomb_viscous: { coulomb: 11 N*m, viscous: 5 N*m*s/rad, smoothing_velocity: 0.01 rad/s }    # 216 N · 0.05; 2e3 · 0.05²

sensors:
  encoder_noise: 1e-4 rad         # as the paper's rig

uncertainty:
  joints:
    shoulder:
      coulomb: { min: 8 N*m, max: 60 N*m }                    # 0.33×–2.5× nominal
      viscous: { min: 6 N*m*s/rad, max: 50 N*m*s/rad }
      disturbance: { min: -100 N*m, nominal: 0 N*m, max: 100 N*m }   # ≈ 1/3 of the 300 N·m gravity torque
      delta_force: 15 N*m
    elbow:
      coulomb: { min: 4 N*m, max: 28 N*m }
      viscous: { min: 2 N*m*s/rad, max: 12.5 N*m*s/rad }
      disturbance: { min: -40 N*m, nominal: 0 N*m, max: 40 N*m }     # ≈ 2/3 of the 64 N·m gravity torque
      delta_force: 8 N*m
  plant:
    payload: { joint: elbow, mass: 3 kg, com: [0.8 m, 0, 0] }   # an unmodelled 3 kg at the tool
    friction_scale: 1.2           # seals 20 % stiffer than identified

controller:
  variant: c2_coulomb_viscous     # the paper's C2 law: matches the friction model given here
  gains:
    k1: 15 1/s                    # ~2.4 Hz position loop, below the hydraulic natural
                                  # frequencies (shoulder 5–10 Hz, elbow 7–9 Hz: the rack-and-pinion
                                  # leverage is smaller than planar2's triangles)
    k2: 800 N*m*s/rad             # shoulder M_ii ≈ 14–47 kg·m² (with payload): k2/M ≈ 17–56 1/s
    k2s: 200 N*m*s/rad            # ≈ 25 % of k2
    k_force: 100 1/s              # ~16 Hz force loop, below the 60 Hz valves
    k_pressure: 40 1/s            # ~6 Hz offside-pressure loop
    gamma1: 0                     # LuGre observers unused by C2
    gamma2: 0
    gamma_force: 1500             # γ_F (N·m/rad): PI zero γ_F/k2 ≈ 2 rad/s, below K1
    gamma_pressure: 400           # PI zero γ_p/k_p = 10 rad/s
    gamma_mismatch: 1000          # PI zero γ_m/k_F = 10 rad/s
    coupling_weight: 1e4          # w1/w2 (N/m): small cross term
  joint_gains:
    elbow:                        # M_ii ≈ 4–6 kg·m²: k2/M ≈ 17–25 1/s
      k2: 100 N*m*s/rad
      k2s: 25 N*m*s/rad
      gamma_force: 200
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
