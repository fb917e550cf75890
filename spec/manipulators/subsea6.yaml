# subsea6 — a 6-DOF subsea hydraulic manipulator of the Schilling Titan 4
# class: azimuth, shoulder pitch, elbow pitch, wrist pitch, wrist yaw, wrist
# roll (the jaw is not modelled). Class figures used (approximate public
# datasheet values of that class): 3000 psi (207 bar) supply, maximum reach
# ~1.9 m, arm weight ~100 kg in air (~78 kg in water), lift ~100 kg at full
# reach, joint ranges azimuth 120°, shoulder 120°, elbow 135°, wrist pitch
# 122°, wrist yaw 105°, wrist roll continuous. Everything else is chosen for
# this example and commented; it is not a model of any particular product.
#
# Actuators: linear cylinders on triangle mountings for shoulder and elbow;
# rack-and-pinion rotary actuators for azimuth, wrist pitch and wrist yaw.
# The wrist roll of such arms is a continuous-rotation hydraulic motor, which
# hydrac does not model: it is represented here by a `linear` stand-in, a
# small cylinder on a 12 mm lever (x = x0 + r·q), limited to ±175°.
#
# Environment: the masses are in-air masses, i.e. the model is the arm on
# deck (factory acceptance test). In water, buoyancy lowers the weight to
# ~78 % while added mass raises the inertia; neither is in this model
# (the schema has one mass per link), so a wet deployment should lower the
# link masses or rely on the adaptive disturbance estimate.
#
# Sign conventions: azimuth about +z (base z up); shoulder, elbow and wrist
# pitch about −y, so a positive angle lifts a link that points along +x;
# wrist yaw about the wrist link's +z, wrist roll about the tool axis +x.
name: subsea6
description: >-
  Six-function subsea hydraulic manipulator of the Titan 4 class: 207 bar
  supply, ~1.9 m reach, triangle-mounted shoulder and elbow cylinders,
  rack-and-pinion wrist and azimuth actuators.

control:
  rate: 300 Hz                    # as the paper's rig; typical of subsea arm controllers (100–1000 Hz)

gravity: [0, 0, -9.81]            # in air, see above

joints:
  - name: azimuth
    kind: revolute
    axis: [0, 0, 1]
    origin: { xyz: [0, 0, 0.15 m] }   # chosen: azimuth bearing 0.15 m above the mounting flange
    limits: [-60 deg, 60 deg]     # class: 120° azimuth range
    velocity_limit: 0.5 rad/s     # chosen: ~1.7× the fastest experiment
    link:                         # shoulder housing: 0.25 × 0.20 × 0.25 m box
      mass: 20 kg                 # chosen; the six links total 88 kg + ~12 kg base ≈ 100 kg (class)
      com: [0.08 m, 0, 0.05 m]
      inertia:
        ixx: 0.171 kg*m^2         # 20·(0.20² + 0.25²)/12
        iyy: 0.208 kg*m^2         # 20·(0.25² + 0.25²)/12
        izz: 0.171 kg*m^2         # 20·(0.25² + 0.20²)/12

  - name: shoulder
    parent: azimuth
    kind: revolute
    axis: [0, -1, 0]
    origin: { xyz: [0.2 m, 0, 0.1 m] }   # shoulder pin on the housing
    limits: [-40 deg, 80 deg]     # class: 120° shoulder range
    velocity_limit: 0.4 rad/s
    link:                         # upper arm: 0.70 m tube, radius 0.07 m
      mass: 25 kg
      com: [0.32 m, 0, 0]
      inertia:                    # solid cylinder: m r²/2 about the tube, m(L²/12 + r²/4) across
        ixx: 0.061 kg*m^2
        iyy: 1.051 kg*m^2
        izz: 1.051 kg*m^2

  - name: elbow
    parent: shoulder
    kind: revolute
    axis: [0, -1, 0]
    origin: { xyz: [0.70 m, 0, 0] }   # upper arm length 0.70 m
    limits: [-145 deg, -10 deg]   # class: 135° elbow range, the forearm folds downwards
    velocity_limit: 0.4 rad/s
    link:                         # forearm: 0.55 m tube, radius 0.06 m
      mass: 18 kg
      com: [0.25 m, 0, 0]
      inertia:
        ixx: 0.0324 kg*m^2        # 18·0.06²/2
        iyy: 0.470 kg*m^2         # 18·(0.55²/12 + 0.06²/4)
        izz: 0.470 kg*m^2

  - name: wrist_pitch
    parent: elbow
    kind: revolute
    axis: [0, -1, 0]
    origin: { xyz: [0.55 m, 0, 0] }   # forearm length 0.55 m
    limits: [-61 deg, 61 deg]     # class: 122° wrist pitch
    velocity_limit: 0.6 rad/s
    link:                         # wrist pitch housing: 0.12 m, radius 0.06 m
      mass: 8 kg
      com: [0.06 m, 0, 0]
      inertia:
        ixx: 0.0144 kg*m^2        # 8·0.06²/2
        iyy: 0.0168 kg*m^2        # 8·(0.12²/12 + 0.06²/4)
        izz: 0.0168 kg*m^2

  - name: wrist_yaw
    parent: wrist_pitch
    kind: revolute
    axis: [0, 0, 1]
    origin: { xyz: [0.12 m, 0, 0] }
    limits: [-52.5 deg, 52.5 deg] # class: 105° wrist yaw
    velocity_limit: 0.6 rad/s
    link:                         # wrist yaw housing, same shape
      mass: 7 kg
      com: [0.06 m, 0, 0]
      inertia:
        ixx: 0.0126 kg*m^2        # 7·0.06²/2
        iyy: 0.0147 kg*m^2        # 7·(0.12²/12 + 0.06²/4)
        izz: 0.0147 kg*m^2

  - name: wrist_roll
    parent: wrist_yaw
    kind: revolute
    axis: [1, 0, 0]
    origin: { xyz: [0.12 m, 0, 0] }
    limits: [-175 deg, 175 deg]   # continuous on the real arm; ±175° for the linear stand-in
    velocity_limit: 1.5 rad/s
    link:                         # jaw assembly: 0.20 m, radius 0.06 m; reach 0.2 + 0.70 + 0.55
      mass: 10 kg                 # + 0.12 + 0.12 + 0.20 = 1.89 m (class ~1.9 m)
      com: [0.10 m, 0, 0]
      inertia:
        ixx: 0.018 kg*m^2         # 10·0.06²/2, about the roll axis
        iyy: 0.0423 kg*m^2        # 10·(0.20²/12 + 0.06²/4)
        izz: 0.0423 kg*m^2

cylinders:
  # Dead volumes are small: the valve pack sits in the arm, close to the
  # actuators (short drilled passages and hoses). Seals for 207 bar and sea
  # water exclusion give higher friction than on a land rig.
  - joint: azimuth
    bore: 50 mm                   # chosen: rack-and-pinion actuator, one 50/28 piston equivalent
    rod: 28 mm
    stroke: 150 mm
    dead_volume: { head: 0.05 L, rod: 0.05 L }
    # Pitch radius 60 mm: y = 0.075 + 0.06·q = 12.2 … 137.8 mm over ±60°
    # (12.2 mm margin at both ends); J_h = 0.06 m/rad; torque 40.6 kN · 0.06 = 2.4 kN·m.
    mounting: { rack_pinion: { radius: 0.06 m, x0: 0.075 m } }
    leakage: 5e-14 m^3/(s*Pa)     # chosen: 0.06 L/min at 207 bar (tight servo-grade actuator)

  - joint: shoulder
    bore: 63 mm                   # chosen so that 100 kg at 1.9 m reach (≈ 2.3 kN·m) is held
    rod: 35 mm                    #   at the weakest leverage: 64.5 kN · 0.054 m = 3.5 kN·m
    stroke: 250 mm
    retracted_length: 436.5 mm    # = stroke + 186.5 mm dead length
    dead_volume: { head: 0.06 L, rod: 0.05 L }
    # Base pivot on the shoulder housing 0.13 m from the shoulder pin, rod pivot
    # on the upper arm 0.57 m out, φ = 59.2°: q + φ = 19.2° … 139.2°,
    # x = 449.3 … 673.8 mm, y = 12.8 … 237.3 mm (12.8 / 12.7 mm margins),
    # J_h = 0.054 … 0.130 m/rad.
    mounting: { triangle: { a: 0.13 m, b: 0.57 m, phi: 59.2 deg } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: elbow
    bore: 50 mm                   # chosen: holds ≈ 1.2 kN·m (100 kg at 1.0 m) at J_h,min:
    rod: 28 mm                    #   40.6 kN · 0.046 m = 1.9 kN·m
    stroke: 320 mm
    retracted_length: 461 mm      # = stroke + 141 mm dead length
    dead_volume: { head: 0.06 L, rod: 0.05 L }
    # Base pivot on the upper arm 0.615 m from the elbow pin, rod pivot on the
    # forearm lever 0.165 m from it, φ = 169.6°: q + φ = 24.6° … 159.6°,
    # x = 470.0 … 771.8 mm, y = 9.0 … 310.8 mm (9.0 / 9.2 mm margins),
    # J_h = 0.046 … 0.165 m/rad.
    mounting: { triangle: { a: 0.615 m, b: 0.165 m, phi: 169.6 deg } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: wrist_pitch
    bore: 50 mm                   # chosen: rack-and-pinion, 50/25 piston equivalent
    rod: 25 mm
    stroke: 75 mm
    dead_volume: { head: 0.03 L, rod: 0.03 L }
    # Pitch radius 25 mm: y = 0.0375 + 0.025·q = 10.9 … 64.1 mm over ±61°;
    # torque 40.6 kN · 0.025 = 1.0 kN·m push, 0.76 kN·m pull
    # (100 kg at 0.44 m ≈ 0.43 kN·m).
    mounting: { rack_pinion: { radius: 0.025 m, x0: 0.0375 m } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: wrist_yaw
    bore: 50 mm                   # as wrist pitch (carries the jaw load when the wrist is pitched)
    rod: 25 mm
    stroke: 70 mm
    dead_volume: { head: 0.03 L, rod: 0.03 L }
    # Pitch radius 25 mm: y = 0.035 + 0.025·q = 12.1 … 57.9 mm over ±52.5°.
    mounting: { rack_pinion: { radius: 0.025 m, x0: 0.035 m } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: wrist_roll
    bore: 32 mm                   # stand-in for the roll motor: 16.6 kN · 0.012 m = 200 N·m
    rod: 18 mm
    stroke: 95 mm
    dead_volume: { head: 0.03 L, rod: 0.03 L }
    # Linear stand-in for a rotary actuator (see the header): lever 12 mm,
    # y = 0.0475 + 0.012·q = 10.8 … 84.2 mm over ±175°; J_h = 0.012 m/rad.
    mounting: { linear: { radius: 0.012 m, x0: 0.0475 m } }
    leakage: 5e-14 m^3/(s*Pa)

hydraulics:
  supply: { constant_pressure: 207 bar }   # class: 3000 psi
  tank: 0.2 MPa                  # return to a pressure-compensated reservoir, ~2 bar above ambient
  bulk_modulus: 0.7 GPa          # lower end of 0.7–1.0 GPa: long umbilical/HPU hoses and compensator
  valves:
    rated_flow: 6 L/min          # datasheet class: small servo/proportional valve, 6 L/min at 70 bar
    rated_drop: 70 bar
    bandwidth: 80 Hz             # servo-valve class (faster than NG6 proportional valves)
    damping: 0.7

friction:
  # Joint-space LuGre. Rotary (rack-and-pinion) actuators: piston seal
  # friction ·r plus gear mesh and bearing friction; cylinders: seal friction
  # (207 bar seals, 400–800 N Coulomb) · J_h at mid-range. σ0 chosen so the
  # presliding deflection α_s = static/σ0 is ≈ 2e-3 rad; σ1 below the
  # critical 2·√(σ0·M).
  azimuth:
    lugre: { sigma0: 3e4 N*m/rad, sigma1: 250 N*m*s/rad, sigma2: 30 N*m*s/rad, static: 60 N*m, coulomb: 45 N*m, stribeck: 0.02 rad/s }
  shoulder:
    lugre: { sigma0: 5e4 N*m/rad, sigma1: 300 N*m*s/rad, sigma2: 60 N*m*s/rad, static: 110 N*m, coulomb: 80 N*m, stribeck: 0.02 rad/s }   # 800 N · 0.1 m
  elbow:
    lugre: { sigma0: 4e4 N*m/rad, sigma1: 200 N*m*s/rad, sigma2: 45 N*m*s/rad, static: 75 N*m, coulomb: 55 N*m, stribeck: 0.02 rad/s }    # 600 N · 0.09 m
  wrist_pitch:
    lugre: { sigma0: 1.4e4 N*m/rad, sigma1: 60 N*m*s/rad, sigma2: 10 N*m*s/rad, static: 28 N*m, coulomb: 20 N*m, stribeck: 0.03 rad/s }
  wrist_yaw:
    lugre: { sigma0: 1.2e4 N*m/rad, sigma1: 50 N*m*s/rad, sigma2: 10 N*m*s/rad, static: 24 N*m, coulomb: 18 N*m, stribeck: 0.03 rad/s }
  wrist_roll:
    lugre: { sigma0: 4e3 N*m/rad, sigma1: 10 N*m*s/rad, sigma2: 3 N*m*s/rad, static: 8 N*m, coulomb: 6 N*m, stribeck: 0.05 rad/s }

sensors:
  encoder_noise: 2e-4 rad         # chosen: resolvers/potentiometers of subsea arms are noisier than
                                  # the paper's 1e-4 rad encoders
  pressure_noise: 20 kPa          # datasheet class: 35 MPa transducer, 0.05 % FS noise

uncertainty:
  # Boxes: friction 0.4×–2.5× nominal, β 0.35–1.4 GPa (covers the plant's 0.85 × 0.7
  # = 0.6 GPa), joint disturbance ± (the 25 kg plant payload's gravity torque
  # + the 22 % buoyancy error in water, rounded up), flow disturbance ± 0.3 L/min.
  joints:
    azimuth:
      sigma0: { min: 1.2e4 N*m/rad, max: 7.5e4 N*m/rad }
      sigma1: { min: 100 N*m*s/rad, max: 625 N*m*s/rad }
      sigma2: { min: 12 N*m*s/rad, max: 75 N*m*s/rad }
      disturbance: { min: -100 N*m, max: 100 N*m }           # current drag, umbilical pull
      bulk_modulus_head: { min: 0.35 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.35 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 20 N*m
      delta_flow: 0.1 L/min
    shoulder:
      sigma0: { min: 2e4 N*m/rad, max: 1.25e5 N*m/rad }
      sigma1: { min: 120 N*m*s/rad, max: 750 N*m*s/rad }
      sigma2: { min: 24 N*m*s/rad, max: 150 N*m*s/rad }
      disturbance: { min: -600 N*m, max: 600 N*m }           # 25 kg at 1.7 m ≈ 420 N·m
      bulk_modulus_head: { min: 0.35 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.35 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 60 N*m
      delta_flow: 0.1 L/min
    elbow:
      sigma0: { min: 1.6e4 N*m/rad, max: 1e5 N*m/rad }
      sigma1: { min: 80 N*m*s/rad, max: 500 N*m*s/rad }
      sigma2: { min: 18 N*m*s/rad, max: 112 N*m*s/rad }
      disturbance: { min: -400 N*m, max: 400 N*m }           # 25 kg at 1.0 m ≈ 245 N·m
      bulk_modulus_head: { min: 0.35 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.35 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 40 N*m
      delta_flow: 0.1 L/min
    wrist_pitch:
      sigma0: { min: 5.6e3 N*m/rad, max: 3.5e4 N*m/rad }
      sigma1: { min: 24 N*m*s/rad, max: 150 N*m*s/rad }
      sigma2: { min: 4 N*m*s/rad, max: 25 N*m*s/rad }
      disturbance: { min: -200 N*m, max: 200 N*m }           # 25 kg at 0.44 m ≈ 110 N·m
      bulk_modulus_head: { min: 0.35 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.35 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.2 L/min, max: 0.2 L/min }
      flow_disturbance_rod: { min: -0.2 L/min, max: 0.2 L/min }
      delta_force: 15 N*m
      delta_flow: 0.05 L/min
    wrist_yaw:
      sigma0: { min: 4.8e3 N*m/rad, max: 3e4 N*m/rad }
      sigma1: { min: 20 N*m*s/rad, max: 125 N*m*s/rad }
      sigma2: { min: 4 N*m*s/rad, max: 25 N*m*s/rad }
      disturbance: { min: -150 N*m, max: 150 N*m }
      bulk_modulus_head: { min: 0.35 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.35 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.2 L/min, max: 0.2 L/min }
      flow_disturbance_rod: { min: -0.2 L/min, max: 0.2 L/min }
      delta_force: 12 N*m
      delta_flow: 0.05 L/min
    wrist_roll:
      sigma0: { min: 1.6e3 N*m/rad, max: 1e4 N*m/rad }
      sigma1: { min: 4 N*m*s/rad, max: 25 N*m*s/rad }
      sigma2: { min: 1.2 N*m*s/rad, max: 7.5 N*m*s/rad }
      disturbance: { min: -40 N*m, max: 40 N*m }             # off-axis tool loads
      bulk_modulus_head: { min: 0.35 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.35 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.1 L/min, max: 0.1 L/min }
      flow_disturbance_rod: { min: -0.1 L/min, max: 0.1 L/min }
      delta_force: 4 N*m
      delta_flow: 0.02 L/min
  plant:
    payload: { joint: wrist_roll, mass: 25 kg, com: [0.20 m, 0, 0] }   # a tool or sample in the jaw
    bulk_modulus_scale: 0.85
    friction_scale: 1.2
    extra_leakage: 2.5e-14 m^3/(s*Pa)   # +50 %

controller:
  variant: c1_lugre
  # Gains are joint-space; k2 ≈ 20–50 × a typical M_ii (ranges below are over
  # the workspace, with the plant payload). k1 stays below the lowest hydraulic
  # natural frequency of each joint: azimuth 3.3–15 Hz (most inertia per unit
  # of actuator stiffness), shoulder 8.7–32, elbow 13–25, wrist pitch 10–28,
  # wrist yaw 15–36, wrist roll ≈ 46 Hz.
  # Gains: none are given here. DESIGN §6.8's rule (core/src/arc/design.rs;
  # `hydrac check` prints every designed gain with the dead times, inertia and
  # stiffness it came from) designs them for the 1-period latency, and the
  # joint_gains below are `hydrac tune`'s refinement of the rule over set1/set2
  # on the true plant and two drawn plants; each value's comment gives its
  # start (the rule's value) and the factor the tuner applied. The tuner ran
  # on the true plant, two drawn plants and the true plant with the softest
  # oil of the boxes (0.4 GPa).
  joint_gains:                    # hydrac tune: cost 1.009 → 0.756 (290 evaluations)
    azimuth:
      k1: 8.1221e0 1/s                        # start 6.095e0 × 1.33
      k2: 4.7001e2 N*m*s/rad                  # start 5.107e2 × 0.92
      k2s: 1.1750e2 N*m*s/rad                 # start 1.277e2 × 0.92
      k_force: 2.1446e1 1/s                   # start 1.927e1 × 1.11
      k_pressure: 3.8535e1 1/s                # start 3.853e1, kept
      gamma1: 2.5942e-3                       # start 2.594e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 3.4820e3                   # start 3.113e3 × 1.12
      gamma_pressure: 3.7123e2                # start 3.712e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 1.5744e7               # start 1.368e7 × 1.15
      k_integral: 1.6492e1                    # start 9.288e0 × 1.78
    shoulder:
      k1: 1.1087e1 1/s                        # start 1.017e1 × 1.09
      k2: 1.3556e3 N*m*s/rad                  # start 8.556e2 × 1.58
      k2s: 3.3890e2 N*m*s/rad                 # start 2.139e2 × 1.58
      k_force: 1.9788e1 1/s                   # start 1.927e1 × 1.03
      k_pressure: 3.8535e1 1/s                # start 3.853e1, kept
      gamma1: 4.3511e-3                       # start 4.351e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 8.2922e3                   # start 8.702e3 × 0.95
      gamma_pressure: 3.7123e2                # start 3.712e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 1.8184e7               # start 1.525e7 × 1.19
      k_integral: 3.0729e1                    # start 2.586e1 × 1.19
    elbow:
      k1: 1.6807e1 1/s                        # start 9.914e0 × 1.70
      k2: 1.5856e2 N*m*s/rad                  # start 2.068e2 × 0.77
      k2s: 3.9639e1 N*m*s/rad                 # start 5.170e1 × 0.77
      k_force: 1.2575e1 1/s                   # start 1.927e1 × 0.65
      k_pressure: 3.8535e1 1/s                # start 3.853e1, kept
      gamma1: 1.2813e-3                       # start 1.281e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 2.0392e3                   # start 2.050e3 × 0.99
      gamma_pressure: 3.7123e2                # start 3.712e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 5.4987e6               # start 6.480e6 × 0.85
      k_integral: 7.0615e1                    # start 2.457e1 × 2.87
    wrist_pitch:
      k1: 2.1207e1 1/s                        # start 2.385e1 × 0.89
      k2: 3.7820e1 N*m*s/rad                  # start 4.534e1 × 0.83
      k2s: 9.4549e0 N*m*s/rad                 # start 1.134e1 × 0.83
      k_force: 2.7338e1 1/s                   # start 1.927e1 × 1.42
      k_pressure: 3.8535e1 1/s                # start 3.853e1, kept
      gamma1: 1.9309e-3                       # start 1.931e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 1.8170e3                   # start 1.081e3 × 1.68
      gamma_pressure: 3.7123e2                # start 3.712e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 4.8392e7               # start 2.604e7 × 1.86
      k_integral: 1.1244e2                    # start 1.422e2 × 0.79
    wrist_yaw:
      k1: 4.0465e1 1/s                        # start 3.211e1 × 1.26
      k2: 1.7206e1 N*m*s/rad                  # start 2.458e1 × 0.70
      k2s: 4.3014e0 N*m*s/rad                 # start 6.146e0 × 0.70
      k_force: 1.1896e1 1/s                   # start 1.927e1 × 0.62
      k_pressure: 3.8535e1 1/s                # start 3.853e1, kept
      gamma1: 1.7375e-3                       # start 1.737e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 8.1273e2                   # start 8.340e2 × 0.97
      gamma_pressure: 3.7123e2                # start 3.712e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 2.8894e7               # start 2.734e7 × 1.06
      k_integral: 4.0935e2                    # start 2.578e2 × 1.59
    wrist_roll:
      k1: 4.8706e1 1/s                        # start 3.211e1 × 1.52
      k2: 4.1578e-1 N*m*s/rad                 # start 7.816e-1 × 0.53
      k2s: 1.0394e-1 N*m*s/rad                # start 1.954e-1 × 0.53
      k_force: 1.1599e1 1/s                   # start 1.927e1 × 0.60
      k_pressure: 3.8535e1 1/s                # start 3.853e1, kept
      gamma1: 1.6571e-4                       # start 1.657e-4, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 2.4122e1                   # start 2.651e1 × 0.91
      gamma_pressure: 3.7123e2                # start 3.712e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 8.4145e6               # start 6.639e6 × 1.27
      k_integral: 5.9306e2                    # start 2.578e2 × 2.30
  offside_pressure: 2 MPa         # p_c ≈ 10 % of supply: back-pressure against cavitation on
                                  # overrunning loads (heavy payloads), still far below supply
  mode_hysteresis: 300 N          # ΔF against F0 = (A_i − A_o)·p_c = 509 N (32/18) … 1924 N (63/35)
  velocity_estimator:
    bandwidth: 20 Hz              # lower than rig4: noisier position sensors
    damping: 0.9
  adaptation:
    # Only D_Fn adapts; the LuGre σ's and β keep their nominal values, as on
    # rig4. Adapting the σ's too (rule gains, `hydrac compare`, default
    # latency): σ0's estimate wandered between its box's ends (3.3e4 ↔ 1e5 on
    # the elbow) under weak excitation, and C1's set1 e_max over the six
    # joints was 2.16 / 4.16 / 3.33 / 2.42 / 1.51 / 3.33 mrad against
    # 1.87 / 4.19 / 1.15 / 1.35 / 1.06 / 2.15 without. Adapting β broke the
    # low-β plants of `hydrac sweep` (run 12, β 0.35 GPa: elbow 25 mrad).
    parameters: [disturbance]
    initial_covariance: 10
    forgetting: 0.998             # ≈ 1.7 s memory at 300 Hz
    covariance_bound: 1000
    regressor_filter: 8 Hz

experiments:
  set1:
    description: >-
      Point-to-point on every joint at once, azimuth leading (as the paper's
      swing joint): slow S-curve moves with dwells, back and forth.
    duration: 20 s
    joints:
      azimuth:
        point_to_point: { from: -0.5 rad, to: 0.5 rad, v_max: 0.3 rad/s, a_max: 0.4 rad/s^2, dwell: 1.5 s }
      shoulder:
        point_to_point: { from: 0.2 rad, to: 0.6 rad, v_max: 0.15 rad/s, a_max: 0.3 rad/s^2, dwell: 1.5 s }
      elbow:
        point_to_point: { from: -1.6 rad, to: -1.2 rad, v_max: 0.15 rad/s, a_max: 0.3 rad/s^2, dwell: 1.5 s }
      wrist_pitch:
        point_to_point: { from: -0.4 rad, to: 0.4 rad, v_max: 0.3 rad/s, a_max: 0.6 rad/s^2, dwell: 1.5 s }
      wrist_yaw:
        point_to_point: { from: -0.3 rad, to: 0.3 rad, v_max: 0.3 rad/s, a_max: 0.6 rad/s^2, dwell: 1.5 s }
      wrist_roll:
        point_to_point: { from: -1.5 rad, to: 1.5 rad, v_max: 0.8 rad/s, a_max: 1.5 rad/s^2, dwell: 1.5 s }
  set2:
    description: >-
      Sines on every joint with a smooth ramp-in, azimuth 15° at 1.0 rad/s.
    duration: 20 s
    joints:
      azimuth:
        sine: { center: 0, amplitude: 15 deg, omega: 1.0 rad/s, ramp_in: 3 s }                 # peak 0.26 rad/s
      shoulder:
        sine: { center: 0.4 rad, amplitude: 5 deg, omega: 0.8 rad/s, ramp_in: 3 s }
      elbow:
        sine: { center: -1.4 rad, amplitude: 8 deg, omega: 0.8 rad/s, phase: 90 deg, ramp_in: 3 s }
      wrist_pitch:
        sine: { center: 0, amplitude: 15 deg, omega: 1.2 rad/s, ramp_in: 3 s }
      wrist_yaw:
        sine: { center: 0, amplitude: 15 deg, omega: 1.2 rad/s, phase: 90 deg, ramp_in: 3 s }
      wrist_roll:
        sine: { center: 0, amplitude: 60 deg, omega: 1.0 rad/s, ramp_in: 3 s }                # peak 1.05 rad/s

