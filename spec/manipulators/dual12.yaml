# dual12 — a dual-arm hydraulic manipulator on a slewing, pitching torso, of
# the class used for nuclear decommissioning and disaster response (remote
# cutting, gripping and handling with two arms at once): a turret on a
# slewing ring, a torso that leans forward on its pitch cylinder, and two
# 5-DOF arms (shoulder yaw, shoulder pitch, elbow, wrist pitch, wrist roll)
# on the torso's shoulders — 12 joints, the language's maximum, as a
# branched kinematic tree (`parent:`): base → slew → torso → {left arm,
# right arm}. The arms are of the Titan class of subsea6 (207 bar,
# ~1.9 m reach from the shoulder yaw axis, ~80 kg each); their links,
# actuators and friction are subsea6's without the wrist yaw. Everything
# else is chosen for this example and commented; it is not a model of any
# particular product.
#
# Actuators: rack-and-pinion rotary actuators for the slew (a double rack,
# one 80/45 piston equivalent), the shoulder yaws and the wrist pitches;
# triangle-mounted cylinders for the torso pitch, the shoulder pitches and
# the elbows; the wrist roll (a hydraulic motor on the real arm, which hydrac
# does not model) is a `linear` stand-in on a 12 mm lever, as in subsea6.
# The slew and torso cylinders have their own, larger valves
# (`cylinders[..].valves`); the arms share `hydraulics.valves`.
#
# Sign conventions: slew about +z (base z up); torso pitch about +y, so a
# positive angle leans the torso (which points along +z) forward, towards +x;
# shoulder yaw about the torso's +z (positive turns an arm pointing along +x
# towards +y, i.e. outwards for the left arm, inwards for the right);
# shoulder, elbow and wrist pitch about −y, so a positive angle lifts a link
# that points along +x; wrist roll about the tool axis +x. The left arm is
# at +y, the right arm at −y. q = 0: torso upright, both arms straight ahead
# and horizontal.
name: dual12
description: >-
  Dual-arm hydraulic manipulator on a slewing, pitching torso (12 joints:
  slew, torso pitch and two 5-DOF Titan-class arms as a branched tree):
  207 bar supply, ~1.9 m reach per arm, 300 Hz control.

control:
  rate: 300 Hz                    # as rig4 and subsea6

gravity: [0, 0, -9.81]            # base z points up

joints:
  # ---------------------------------------------------------------- torso
  - name: slew
    # on the fixed base (the carrier's deck)
    kind: revolute
    axis: [0, 0, 1]
    origin: { xyz: [0, 0, 0.40 m] }   # chosen: slewing ring on a 0.4 m pedestal
    limits: [-90 deg, 90 deg]     # chosen: a rack-and-pinion slew (a motor would turn continuously)
    velocity_limit: 0.5 rad/s     # chosen: ~2× the fastest experiment
    link:                         # turret: slewing ring, valve manifold, torso cylinder base; 0.6 × 0.6 × 0.3 m box
      mass: 150 kg                # chosen (steel turret); total ≈ 150 + 100 + 2 · 81 = 412 kg
      com: [-0.05 m, 0, 0.15 m]   # slightly behind the axis: the manifold sits at the back
      inertia:
        ixx: 5.625 kg*m^2         # 150·(0.6² + 0.3²)/12
        iyy: 5.625 kg*m^2         # 150·(0.6² + 0.3²)/12
        izz: 9.0 kg*m^2           # 150·(0.6² + 0.6²)/12

  - name: torso
    parent: slew
    kind: revolute
    axis: [0, 1, 0]               # positive leans forward
    origin: { xyz: [0, 0, 0.35 m] }   # torso pitch pin on top of the turret
    limits: [-15 deg, 35 deg]     # chosen: lean back 15°, forward 35° (reach down in front)
    velocity_limit: 0.3 rad/s
    link:                         # torso: 0.3 (x) × 0.8 (y) × 0.6 (z) m box, both shoulders on top
      mass: 100 kg
      com: [0, 0, 0.30 m]
      inertia:
        ixx: 8.333 kg*m^2         # 100·(0.8² + 0.6²)/12
        iyy: 3.75 kg*m^2          # 100·(0.3² + 0.6²)/12
        izz: 6.083 kg*m^2         # 100·(0.3² + 0.8²)/12

  # ---------------------------------------------------------------- left arm
  - name: l_shoulder_yaw
    parent: torso
    kind: revolute
    axis: [0, 0, 1]
    origin: { xyz: [0.10 m, 0.40 m, 0.55 m] }   # left shoulder, 0.40 m to +y of the torso's mid-plane
    limits: [-60 deg, 60 deg]     # as subsea6's azimuth (Titan class: 120°)
    velocity_limit: 0.5 rad/s
    link:                         # shoulder housing: 0.25 × 0.20 × 0.25 m box (subsea6)
      mass: 20 kg                 # the five links total 81 kg (subsea6 without the wrist yaw)
      com: [0.08 m, 0, 0.05 m]
      inertia:
        ixx: 0.171 kg*m^2         # 20·(0.20² + 0.25²)/12
        iyy: 0.208 kg*m^2         # 20·(0.25² + 0.25²)/12
        izz: 0.171 kg*m^2         # 20·(0.25² + 0.20²)/12

  - name: l_shoulder_pitch
    parent: l_shoulder_yaw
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

  - name: l_elbow
    parent: l_shoulder_pitch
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

  - name: l_wrist_pitch
    parent: l_elbow
    kind: revolute
    axis: [0, -1, 0]
    origin: { xyz: [0.55 m, 0, 0] }   # forearm length 0.55 m
    limits: [-61 deg, 61 deg]     # class: 122° wrist pitch
    velocity_limit: 0.6 rad/s
    link:                         # wrist housing: 0.24 m, radius 0.06 m (pitch and the roll drive)
      mass: 8 kg
      com: [0.10 m, 0, 0]
      inertia:
        ixx: 0.0144 kg*m^2        # 8·0.06²/2
        iyy: 0.0456 kg*m^2        # 8·(0.24²/12 + 0.06²/4)
        izz: 0.0456 kg*m^2

  - name: l_wrist_roll
    parent: l_wrist_pitch
    kind: revolute
    axis: [1, 0, 0]
    origin: { xyz: [0.24 m, 0, 0] }
    limits: [-175 deg, 175 deg]   # continuous on the real arm; ±175° for the linear stand-in
    velocity_limit: 1.5 rad/s
    link:                         # jaw or tool: 0.20 m, radius 0.06 m; reach from the yaw axis
      mass: 10 kg                 # 0.2 + 0.70 + 0.55 + 0.24 + 0.20 = 1.89 m (class ~1.9 m)
      com: [0.10 m, 0, 0]
      inertia:
        ixx: 0.018 kg*m^2         # 10·0.06²/2, about the roll axis
        iyy: 0.0423 kg*m^2        # 10·(0.20²/12 + 0.06²/4)
        izz: 0.0423 kg*m^2

  # ---------------------------------------------------------------- right arm
  - name: r_shoulder_yaw
    parent: torso
    kind: revolute
    axis: [0, 0, 1]
    origin: { xyz: [0.10 m, -0.40 m, 0.55 m] }   # right shoulder, 0.40 m to −y of the torso's mid-plane
    limits: [-60 deg, 60 deg]     # as subsea6's azimuth (Titan class: 120°)
    velocity_limit: 0.5 rad/s
    link:                         # shoulder housing: 0.25 × 0.20 × 0.25 m box (subsea6)
      mass: 20 kg                 # the five links total 81 kg (subsea6 without the wrist yaw)
      com: [0.08 m, 0, 0.05 m]
      inertia:
        ixx: 0.171 kg*m^2         # 20·(0.20² + 0.25²)/12
        iyy: 0.208 kg*m^2         # 20·(0.25² + 0.25²)/12
        izz: 0.171 kg*m^2         # 20·(0.25² + 0.20²)/12

  - name: r_shoulder_pitch
    parent: r_shoulder_yaw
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

  - name: r_elbow
    parent: r_shoulder_pitch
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

  - name: r_wrist_pitch
    parent: r_elbow
    kind: revolute
    axis: [0, -1, 0]
    origin: { xyz: [0.55 m, 0, 0] }   # forearm length 0.55 m
    limits: [-61 deg, 61 deg]     # class: 122° wrist pitch
    velocity_limit: 0.6 rad/s
    link:                         # wrist housing: 0.24 m, radius 0.06 m (pitch and the roll drive)
      mass: 8 kg
      com: [0.10 m, 0, 0]
      inertia:
        ixx: 0.0144 kg*m^2        # 8·0.06²/2
        iyy: 0.0456 kg*m^2        # 8·(0.24²/12 + 0.06²/4)
        izz: 0.0456 kg*m^2

  - name: r_wrist_roll
    parent: r_wrist_pitch
    kind: revolute
    axis: [1, 0, 0]
    origin: { xyz: [0.24 m, 0, 0] }
    limits: [-175 deg, 175 deg]   # continuous on the real arm; ±175° for the linear stand-in
    velocity_limit: 1.5 rad/s
    link:                         # jaw or tool: 0.20 m, radius 0.06 m; reach from the yaw axis
      mass: 10 kg                 # 0.2 + 0.70 + 0.55 + 0.24 + 0.20 = 1.89 m (class ~1.9 m)
      com: [0.10 m, 0, 0]
      inertia:
        ixx: 0.018 kg*m^2         # 10·0.06²/2, about the roll axis
        iyy: 0.0423 kg*m^2        # 10·(0.20²/12 + 0.06²/4)
        izz: 0.0423 kg*m^2

cylinders:
  # ---------------------------------------------------------------- torso
  - joint: slew
    bore: 80 mm                   # chosen: double-rack slew actuator, one 80/45 piston equivalent
    rod: 45 mm
    stroke: 340 mm
    dead_volume: { head: 0.15 L, rod: 0.15 L }   # manifold on the turret: short passages
    # Pitch radius 100 mm: y = 0.170 + 0.1·q = 12.9 … 327.1 mm over ±90°
    # (12.9 mm margin at both ends); J_h = 0.1 m/rad; torque 104 kN · 0.1 =
    # 10.4 kN·m push, 71 kN · 0.1 = 7.1 kN·m pull (both arms out with 25 kg
    # each: I_zz ≈ 300 kg·m², 0.3 rad/s² ≈ 0.1 kN·m; the rest is for the
    # slewing ring's friction and the torso leaning 35°).
    mounting: { rack_pinion: { radius: 0.1 m, x0: 0.17 m } }
    leakage: 5e-14 m^3/(s*Pa)     # chosen: tight servo-grade actuator, as subsea6
    valves:                       # datasheet class: NG6 servo-proportional valve, 20 L/min at 70 bar
      rated_flow: 20 L/min        # the slew needs 9 L/min at 0.3 rad/s (J_h · A_head · q̇)
      rated_drop: 70 bar
      bandwidth: 60 Hz
      damping: 0.7

  - joint: torso
    bore: 63 mm                   # chosen: the upper body (≈ 310 kg with a 25 kg payload, COM ≈ 0.9 m
    rod: 35 mm                    #   ahead of the pin at 35° lean ≈ 2.7 kN·m) is held with margin
    stroke: 200 mm
    retracted_length: 360 mm      # = stroke + 160 mm dead length
    dead_volume: { head: 0.08 L, rod: 0.06 L }
    # Base pivot on the turret 0.499 m from the torso pin, rod pivot on the torso
    # 0.213 m from it, φ = 57.17° (`hydrac mount --margin 10mm`'s proposal):
    # x = 370.0 … 550.0 mm, y = 10.0 … 190.0 mm (10 mm margins), J_h = 0.193 …
    # 0.213 m/rad; torque at supply 12.4 kN·m extending, 8.5 kN·m retracting.
    mounting: { triangle: { a: 0.4991 m, b: 0.2130 m, phi: 57.17 deg } }
    leakage: 5e-14 m^3/(s*Pa)
    friction:                     # seals of a 63 mm cylinder at 207 bar, in cylinder units (N, m/s)
      lugre: { sigma0: 2.5e6 N/m, sigma1: 1.5e4 N*s/m, sigma2: 4e3 N*s/m, static: 1000 N, coulomb: 750 N, stribeck: 4 mm/s }
    valves:                       # as the slew's
      rated_flow: 20 L/min
      rated_drop: 70 bar
      bandwidth: 60 Hz
      damping: 0.7

  # ---------------------------------------------------------------- left arm (subsea6's actuators)
  - joint: l_shoulder_yaw
    bore: 50 mm                   # rack-and-pinion actuator, one 50/28 piston equivalent
    rod: 28 mm
    stroke: 150 mm
    dead_volume: { head: 0.05 L, rod: 0.05 L }
    # Pitch radius 60 mm: y = 0.075 + 0.06·q = 12.2 … 137.8 mm over ±60°;
    # torque 40.6 kN · 0.06 = 2.4 kN·m.
    mounting: { rack_pinion: { radius: 0.06 m, x0: 0.075 m } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: l_shoulder_pitch
    bore: 63 mm                   # holds 100 kg at 1.9 m reach (≈ 2.3 kN·m) at the weakest leverage:
    rod: 35 mm                    #   64.5 kN · 0.054 m = 3.5 kN·m
    stroke: 250 mm
    retracted_length: 436.5 mm    # = stroke + 186.5 mm dead length
    dead_volume: { head: 0.06 L, rod: 0.05 L }
    # x = 449.3 … 673.8 mm, y = 12.8 … 237.3 mm, J_h = 0.054 … 0.130 m/rad (subsea6).
    mounting: { triangle: { a: 0.13 m, b: 0.57 m, phi: 59.2 deg } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: l_elbow
    bore: 50 mm                   # holds ≈ 1.2 kN·m (100 kg at 1.0 m) at J_h,min: 40.6 kN · 0.046 m = 1.9 kN·m
    rod: 28 mm
    stroke: 320 mm
    retracted_length: 461 mm      # = stroke + 141 mm dead length
    dead_volume: { head: 0.06 L, rod: 0.05 L }
    # x = 470.0 … 771.8 mm, y = 9.0 … 310.8 mm, J_h = 0.046 … 0.165 m/rad (subsea6).
    mounting: { triangle: { a: 0.615 m, b: 0.165 m, phi: 169.6 deg } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: l_wrist_pitch
    bore: 50 mm                   # rack-and-pinion, 50/25 piston equivalent
    rod: 25 mm
    stroke: 75 mm
    dead_volume: { head: 0.03 L, rod: 0.03 L }
    # Pitch radius 25 mm: y = 0.0375 + 0.025·q = 10.9 … 64.1 mm over ±61°;
    # torque 40.6 kN · 0.025 = 1.0 kN·m push (100 kg at 0.44 m ≈ 0.43 kN·m).
    mounting: { rack_pinion: { radius: 0.025 m, x0: 0.0375 m } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: l_wrist_roll
    bore: 32 mm                   # stand-in for the roll motor: 16.6 kN · 0.012 m = 200 N·m
    rod: 18 mm
    stroke: 95 mm
    dead_volume: { head: 0.03 L, rod: 0.03 L }
    # Lever 12 mm: y = 0.0475 + 0.012·q = 10.8 … 84.2 mm over ±175°.
    mounting: { linear: { radius: 0.012 m, x0: 0.0475 m } }
    leakage: 5e-14 m^3/(s*Pa)

  # ---------------------------------------------------------------- right arm (subsea6's actuators)
  - joint: r_shoulder_yaw
    bore: 50 mm                   # rack-and-pinion actuator, one 50/28 piston equivalent
    rod: 28 mm
    stroke: 150 mm
    dead_volume: { head: 0.05 L, rod: 0.05 L }
    # Pitch radius 60 mm: y = 0.075 + 0.06·q = 12.2 … 137.8 mm over ±60°;
    # torque 40.6 kN · 0.06 = 2.4 kN·m.
    mounting: { rack_pinion: { radius: 0.06 m, x0: 0.075 m } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: r_shoulder_pitch
    bore: 63 mm                   # holds 100 kg at 1.9 m reach (≈ 2.3 kN·m) at the weakest leverage:
    rod: 35 mm                    #   64.5 kN · 0.054 m = 3.5 kN·m
    stroke: 250 mm
    retracted_length: 436.5 mm    # = stroke + 186.5 mm dead length
    dead_volume: { head: 0.06 L, rod: 0.05 L }
    # x = 449.3 … 673.8 mm, y = 12.8 … 237.3 mm, J_h = 0.054 … 0.130 m/rad (subsea6).
    mounting: { triangle: { a: 0.13 m, b: 0.57 m, phi: 59.2 deg } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: r_elbow
    bore: 50 mm                   # holds ≈ 1.2 kN·m (100 kg at 1.0 m) at J_h,min: 40.6 kN · 0.046 m = 1.9 kN·m
    rod: 28 mm
    stroke: 320 mm
    retracted_length: 461 mm      # = stroke + 141 mm dead length
    dead_volume: { head: 0.06 L, rod: 0.05 L }
    # x = 470.0 … 771.8 mm, y = 9.0 … 310.8 mm, J_h = 0.046 … 0.165 m/rad (subsea6).
    mounting: { triangle: { a: 0.615 m, b: 0.165 m, phi: 169.6 deg } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: r_wrist_pitch
    bore: 50 mm                   # rack-and-pinion, 50/25 piston equivalent
    rod: 25 mm
    stroke: 75 mm
    dead_volume: { head: 0.03 L, rod: 0.03 L }
    # Pitch radius 25 mm: y = 0.0375 + 0.025·q = 10.9 … 64.1 mm over ±61°;
    # torque 40.6 kN · 0.025 = 1.0 kN·m push (100 kg at 0.44 m ≈ 0.43 kN·m).
    mounting: { rack_pinion: { radius: 0.025 m, x0: 0.0375 m } }
    leakage: 5e-14 m^3/(s*Pa)

  - joint: r_wrist_roll
    bore: 32 mm                   # stand-in for the roll motor: 16.6 kN · 0.012 m = 200 N·m
    rod: 18 mm
    stroke: 95 mm
    dead_volume: { head: 0.03 L, rod: 0.03 L }
    # Lever 12 mm: y = 0.0475 + 0.012·q = 10.8 … 84.2 mm over ±175°.
    mounting: { linear: { radius: 0.012 m, x0: 0.0475 m } }
    leakage: 5e-14 m^3/(s*Pa)

hydraulics:
  supply: { constant_pressure: 207 bar }   # 3000 psi, as the Titan-class arms
  tank: 0.2 MPa
  bulk_modulus: 0.8 GPa          # hoses along the arms; shorter lines to the power unit than subsea6's umbilical
  valves:                        # the arms' valves (the slew and the torso have their own, above)
    rated_flow: 6 L/min          # datasheet class: small servo/proportional valve, 6 L/min at 70 bar
    rated_drop: 70 bar
    bandwidth: 80 Hz
    damping: 0.7

friction:
  # Joint-space LuGre (the torso cylinder's is given in cylinder units above).
  # The slew: slewing-ring bearing under the upper body's moment plus the
  # racks' seals and the mesh; the arms: subsea6's. σ0 chosen so that the
  # presliding deflection static/σ0 is ≈ 2e-3 rad; σ1 below the critical
  # 2·√(σ0·M).
  slew:
    lugre: { sigma0: 1.5e5 N*m/rad, sigma1: 1500 N*m*s/rad, sigma2: 200 N*m*s/rad, static: 300 N*m, coulomb: 220 N*m, stribeck: 0.02 rad/s }
  l_shoulder_yaw:
    lugre: { sigma0: 3e4 N*m/rad, sigma1: 250 N*m*s/rad, sigma2: 30 N*m*s/rad, static: 60 N*m, coulomb: 45 N*m, stribeck: 0.02 rad/s }
  l_shoulder_pitch:
    lugre: { sigma0: 5e4 N*m/rad, sigma1: 300 N*m*s/rad, sigma2: 60 N*m*s/rad, static: 110 N*m, coulomb: 80 N*m, stribeck: 0.02 rad/s }
  l_elbow:
    lugre: { sigma0: 4e4 N*m/rad, sigma1: 200 N*m*s/rad, sigma2: 45 N*m*s/rad, static: 75 N*m, coulomb: 55 N*m, stribeck: 0.02 rad/s }
  l_wrist_pitch:
    lugre: { sigma0: 1.4e4 N*m/rad, sigma1: 60 N*m*s/rad, sigma2: 10 N*m*s/rad, static: 28 N*m, coulomb: 20 N*m, stribeck: 0.03 rad/s }
  l_wrist_roll:
    lugre: { sigma0: 4e3 N*m/rad, sigma1: 10 N*m*s/rad, sigma2: 3 N*m*s/rad, static: 8 N*m, coulomb: 6 N*m, stribeck: 0.05 rad/s }
  r_shoulder_yaw:
    lugre: { sigma0: 3e4 N*m/rad, sigma1: 250 N*m*s/rad, sigma2: 30 N*m*s/rad, static: 60 N*m, coulomb: 45 N*m, stribeck: 0.02 rad/s }
  r_shoulder_pitch:
    lugre: { sigma0: 5e4 N*m/rad, sigma1: 300 N*m*s/rad, sigma2: 60 N*m*s/rad, static: 110 N*m, coulomb: 80 N*m, stribeck: 0.02 rad/s }
  r_elbow:
    lugre: { sigma0: 4e4 N*m/rad, sigma1: 200 N*m*s/rad, sigma2: 45 N*m*s/rad, static: 75 N*m, coulomb: 55 N*m, stribeck: 0.02 rad/s }
  r_wrist_pitch:
    lugre: { sigma0: 1.4e4 N*m/rad, sigma1: 60 N*m*s/rad, sigma2: 10 N*m*s/rad, static: 28 N*m, coulomb: 20 N*m, stribeck: 0.03 rad/s }
  r_wrist_roll:
    lugre: { sigma0: 4e3 N*m/rad, sigma1: 10 N*m*s/rad, sigma2: 3 N*m*s/rad, static: 8 N*m, coulomb: 6 N*m, stribeck: 0.05 rad/s }

sensors:
  encoder_noise: 2e-4 rad         # resolvers, as subsea6
  pressure_noise: 20 kPa          # datasheet class: 35 MPa transducer, 0.05 % FS noise

uncertainty:
  # Boxes: friction 0.4×–2.5× nominal, β 0.4–1.6 GPa (covers the plant's
  # 0.85 × 0.8 = 0.68 GPa), joint disturbance ± (the 25 kg plant payload's
  # gravity torque, rounded up), flow disturbance ± 0.3 L/min (arms) and
  # ± 1 L/min (slew, torso: the larger valves).
  joints:
    slew:
      sigma0: { min: 6e4 N*m/rad, max: 3.75e5 N*m/rad }
      sigma1: { min: 600 N*m*s/rad, max: 3750 N*m*s/rad }
      sigma2: { min: 80 N*m*s/rad, max: 500 N*m*s/rad }
      disturbance: { min: -500 N*m, max: 500 N*m }           # hoses and cable chain, the torso leaning
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -1 L/min, max: 1 L/min }
      flow_disturbance_rod: { min: -1 L/min, max: 1 L/min }
      delta_force: 100 N*m
      delta_flow: 0.3 L/min
    torso:                        # σ's in cylinder units, like its friction
      sigma0: { min: 1e6 N/m, max: 6.25e6 N/m }
      sigma1: { min: 6e3 N*s/m, max: 3.75e4 N*s/m }
      sigma2: { min: 1.6e3 N*s/m, max: 1e4 N*s/m }
      disturbance: { min: -1000 N*m, max: 1000 N*m }         # 25 kg at 2.4 m ≈ 590 N·m, tool reactions
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -1 L/min, max: 1 L/min }
      flow_disturbance_rod: { min: -1 L/min, max: 1 L/min }
      delta_force: 150 N*m
      delta_flow: 0.3 L/min
    l_shoulder_yaw:
      sigma0: { min: 1.2e4 N*m/rad, max: 7.5e4 N*m/rad }
      sigma1: { min: 100 N*m*s/rad, max: 625 N*m*s/rad }
      sigma2: { min: 12 N*m*s/rad, max: 75 N*m*s/rad }
      disturbance: { min: -200 N*m, max: 200 N*m }           # the payload's gravity with the torso leaning
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 20 N*m
      delta_flow: 0.1 L/min
    l_shoulder_pitch:
      sigma0: { min: 2e4 N*m/rad, max: 1.25e5 N*m/rad }
      sigma1: { min: 120 N*m*s/rad, max: 750 N*m*s/rad }
      sigma2: { min: 24 N*m*s/rad, max: 150 N*m*s/rad }
      disturbance: { min: -600 N*m, max: 600 N*m }           # 25 kg at 1.7 m ≈ 420 N·m
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 60 N*m
      delta_flow: 0.1 L/min
    l_elbow:
      sigma0: { min: 1.6e4 N*m/rad, max: 1e5 N*m/rad }
      sigma1: { min: 80 N*m*s/rad, max: 500 N*m*s/rad }
      sigma2: { min: 18 N*m*s/rad, max: 112 N*m*s/rad }
      disturbance: { min: -400 N*m, max: 400 N*m }           # 25 kg at 1.0 m ≈ 245 N·m
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 40 N*m
      delta_flow: 0.1 L/min
    l_wrist_pitch:
      sigma0: { min: 5.6e3 N*m/rad, max: 3.5e4 N*m/rad }
      sigma1: { min: 24 N*m*s/rad, max: 150 N*m*s/rad }
      sigma2: { min: 4 N*m*s/rad, max: 25 N*m*s/rad }
      disturbance: { min: -200 N*m, max: 200 N*m }           # 25 kg at 0.44 m ≈ 110 N·m
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.2 L/min, max: 0.2 L/min }
      flow_disturbance_rod: { min: -0.2 L/min, max: 0.2 L/min }
      delta_force: 15 N*m
      delta_flow: 0.05 L/min
    l_wrist_roll:
      sigma0: { min: 1.6e3 N*m/rad, max: 1e4 N*m/rad }
      sigma1: { min: 4 N*m*s/rad, max: 25 N*m*s/rad }
      sigma2: { min: 1.2 N*m*s/rad, max: 7.5 N*m*s/rad }
      disturbance: { min: -40 N*m, max: 40 N*m }             # off-axis tool loads
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.1 L/min, max: 0.1 L/min }
      flow_disturbance_rod: { min: -0.1 L/min, max: 0.1 L/min }
      delta_force: 4 N*m
      delta_flow: 0.02 L/min
    r_shoulder_yaw:
      sigma0: { min: 1.2e4 N*m/rad, max: 7.5e4 N*m/rad }
      sigma1: { min: 100 N*m*s/rad, max: 625 N*m*s/rad }
      sigma2: { min: 12 N*m*s/rad, max: 75 N*m*s/rad }
      disturbance: { min: -200 N*m, max: 200 N*m }           # the payload's gravity with the torso leaning
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 20 N*m
      delta_flow: 0.1 L/min
    r_shoulder_pitch:
      sigma0: { min: 2e4 N*m/rad, max: 1.25e5 N*m/rad }
      sigma1: { min: 120 N*m*s/rad, max: 750 N*m*s/rad }
      sigma2: { min: 24 N*m*s/rad, max: 150 N*m*s/rad }
      disturbance: { min: -600 N*m, max: 600 N*m }           # 25 kg at 1.7 m ≈ 420 N·m
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 60 N*m
      delta_flow: 0.1 L/min
    r_elbow:
      sigma0: { min: 1.6e4 N*m/rad, max: 1e5 N*m/rad }
      sigma1: { min: 80 N*m*s/rad, max: 500 N*m*s/rad }
      sigma2: { min: 18 N*m*s/rad, max: 112 N*m*s/rad }
      disturbance: { min: -400 N*m, max: 400 N*m }           # 25 kg at 1.0 m ≈ 245 N·m
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.3 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, max: 0.3 L/min }
      delta_force: 40 N*m
      delta_flow: 0.1 L/min
    r_wrist_pitch:
      sigma0: { min: 5.6e3 N*m/rad, max: 3.5e4 N*m/rad }
      sigma1: { min: 24 N*m*s/rad, max: 150 N*m*s/rad }
      sigma2: { min: 4 N*m*s/rad, max: 25 N*m*s/rad }
      disturbance: { min: -200 N*m, max: 200 N*m }           # 25 kg at 0.44 m ≈ 110 N·m
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.2 L/min, max: 0.2 L/min }
      flow_disturbance_rod: { min: -0.2 L/min, max: 0.2 L/min }
      delta_force: 15 N*m
      delta_flow: 0.05 L/min
    r_wrist_roll:
      sigma0: { min: 1.6e3 N*m/rad, max: 1e4 N*m/rad }
      sigma1: { min: 4 N*m*s/rad, max: 25 N*m*s/rad }
      sigma2: { min: 1.2 N*m*s/rad, max: 7.5 N*m*s/rad }
      disturbance: { min: -40 N*m, max: 40 N*m }             # off-axis tool loads
      bulk_modulus_head: { min: 0.4 GPa, max: 1.6 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.6 GPa }
      flow_disturbance_head: { min: -0.1 L/min, max: 0.1 L/min }
      flow_disturbance_rod: { min: -0.1 L/min, max: 0.1 L/min }
      delta_force: 4 N*m
      delta_flow: 0.02 L/min
  plant:
    payload: { joint: l_wrist_roll, mass: 25 kg, com: [0.20 m, 0, 0] }   # a tool in the left jaw; the right one is empty
    disturbance: { r_wrist_pitch: 30 N*m }   # the right arm's hose bundle pulling on its wrist
    bulk_modulus_scale: 0.85
    friction_scale: 1.2
    extra_leakage: 2.5e-14 m^3/(s*Pa)   # +50 %

controller:
  variant: c1_lugre
  # No gains are given: every gain is DESIGN §6.8's rule (core/src/arc/design.rs),
  # designed from the hydraulic stiffness, the inertia, the valves, the control
  # rate and the one-period latency; `hydrac check` prints them all.
  offside_pressure: 2 MPa         # p_c ≈ 10 % of supply, as subsea6
  mode_hysteresis: 300 N          # ΔF against F0 = (A_i − A_o)·p_c = 509 N (32/18) … 3181 N (80/45)
  velocity_estimator:
    bandwidth: 20 Hz              # resolvers, as subsea6
    damping: 0.9
  adaptation:
    parameters: [disturbance]     # D_Fn only, as rig4 and subsea6 (docs/gains.md says why)
    initial_covariance: 10
    forgetting: 0.998             # ≈ 1.7 s memory at 300 Hz
    covariance_bound: 1000
    regressor_filter: 8 Hz

experiments:
  set1:
    description: >-
      Point-to-point on every joint at once: the slew leading, the torso
      leaning forward and back, the arms opening and closing mirror-wise.
    duration: 20 s
    joints:
      slew:
        point_to_point: { from: -0.5 rad, to: 0.5 rad, v_max: 0.25 rad/s, a_max: 0.3 rad/s^2, dwell: 1.5 s }
      torso:
        point_to_point: { from: 0, to: 0.3 rad, v_max: 0.1 rad/s, a_max: 0.2 rad/s^2, dwell: 1.5 s }
      l_shoulder_yaw:
        point_to_point: { from: -0.2 rad, to: 0.5 rad, v_max: 0.3 rad/s, a_max: 0.4 rad/s^2, dwell: 1.5 s }
      l_shoulder_pitch:
        point_to_point: { from: 0.2 rad, to: 0.6 rad, v_max: 0.15 rad/s, a_max: 0.3 rad/s^2, dwell: 1.5 s }
      l_elbow:
        point_to_point: { from: -1.6 rad, to: -1.2 rad, v_max: 0.15 rad/s, a_max: 0.3 rad/s^2, dwell: 1.5 s }
      l_wrist_pitch:
        point_to_point: { from: -0.4 rad, to: 0.4 rad, v_max: 0.3 rad/s, a_max: 0.6 rad/s^2, dwell: 1.5 s }
      l_wrist_roll:
        point_to_point: { from: -1.5 rad, to: 1.5 rad, v_max: 0.8 rad/s, a_max: 1.5 rad/s^2, dwell: 1.5 s }
      r_shoulder_yaw:
        point_to_point: { from: 0.2 rad, to: -0.5 rad, v_max: 0.3 rad/s, a_max: 0.4 rad/s^2, dwell: 1.5 s }
      r_shoulder_pitch:
        point_to_point: { from: 0.2 rad, to: 0.6 rad, v_max: 0.15 rad/s, a_max: 0.3 rad/s^2, dwell: 1.5 s }
      r_elbow:
        point_to_point: { from: -1.6 rad, to: -1.2 rad, v_max: 0.15 rad/s, a_max: 0.3 rad/s^2, dwell: 1.5 s }
      r_wrist_pitch:
        point_to_point: { from: -0.4 rad, to: 0.4 rad, v_max: 0.3 rad/s, a_max: 0.6 rad/s^2, dwell: 1.5 s }
      r_wrist_roll:
        point_to_point: { from: 1.5 rad, to: -1.5 rad, v_max: 0.8 rad/s, a_max: 1.5 rad/s^2, dwell: 1.5 s }
  set2:
    description: >-
      Sines on every joint with a smooth ramp-in, the slew 12° at 0.8 rad/s,
      the arms out of phase with each other.
    duration: 20 s
    joints:
      slew:
        sine: { center: 0, amplitude: 12 deg, omega: 0.8 rad/s, ramp_in: 3 s }                # peak 0.17 rad/s
      torso:
        sine: { center: 0.15 rad, amplitude: 4 deg, omega: 0.6 rad/s, ramp_in: 3 s }
      l_shoulder_yaw:
        sine: { center: 0.2 rad, amplitude: 15 deg, omega: 1.0 rad/s, phase: 0 deg, ramp_in: 3 s }
      l_shoulder_pitch:
        sine: { center: 0.4 rad, amplitude: 5 deg, omega: 0.8 rad/s, phase: 0 deg, ramp_in: 3 s }
      l_elbow:
        sine: { center: -1.4 rad, amplitude: 8 deg, omega: 0.8 rad/s, phase: 90 deg, ramp_in: 3 s }
      l_wrist_pitch:
        sine: { center: 0, amplitude: 15 deg, omega: 1.2 rad/s, phase: 0 deg, ramp_in: 3 s }
      l_wrist_roll:
        sine: { center: 0, amplitude: 60 deg, omega: 1.0 rad/s, phase: 0 deg, ramp_in: 3 s }           # peak 1.05 rad/s
      r_shoulder_yaw:
        sine: { center: -0.2 rad, amplitude: 15 deg, omega: 1.0 rad/s, phase: 180 deg, ramp_in: 3 s }
      r_shoulder_pitch:
        sine: { center: 0.4 rad, amplitude: 5 deg, omega: 0.8 rad/s, phase: 180 deg, ramp_in: 3 s }
      r_elbow:
        sine: { center: -1.4 rad, amplitude: 8 deg, omega: 0.8 rad/s, phase: 270 deg, ramp_in: 3 s }
      r_wrist_pitch:
        sine: { center: 0, amplitude: 15 deg, omega: 1.2 rad/s, phase: 180 deg, ramp_in: 3 s }
      r_wrist_roll:
        sine: { center: 0, amplitude: 60 deg, omega: 1.0 rad/s, phase: 180 deg, ramp_in: 3 s }           # peak 1.05 rad/s

rig:
  interface: can0
  sensor_timeout: 10 ms           # 3 control periods at 300 Hz
  limits:
    max_pressure: 28 MPa          # port relief class above the 20.7 MPa supply: the rod side of an
                                  # overrunning load intensifies above supply
    joint_margin: 2 deg           # stop 2° inside the joint limits
  fault_reaction: close_valves    # both valves closed, the load is held
  # CANopen-style map as rig4's: one sensor node per joint sends TPDO1
  # (0x181–0x18C: position, the 8-bit rolling sample counter, both chamber
  # pressures), the valve amplifiers receive one RPDO1 per two cylinders
  # (0x201–0x206), the operator console sends a high-priority stop frame and
  # the controller a heartbeat for the amplifiers' watchdog. Little-endian.
  # 19 frames per period at 300 Hz ≈ 5,700 frames/s: a 1 Mbit/s bus at ≈ 75 %
  # load (a real machine would split the arms over two buses).
  frames:
    - name: operator_status
      id: 0x050
      dlc: 1
      direction: rx
      signals:
        - { binds: operator.stop, start_bit: 0, length: 1 }          # 1 = stop pressed
    - name: controller_heartbeat
      id: 0x060
      dlc: 1
      direction: tx
      signals:
        - { binds: rig.heartbeat, start_bit: 0, length: 8 }          # rolling counter, +1 per period
    - name: slew_sensors
      id: 0x181
      direction: rx
      signals:
        - { binds: slew.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }     # rad, ±8.39 rad
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }                            # +1 per period, wraps at 256
        - { binds: slew.head_pressure, start_bit: 32, length: 16, scale: 1000 }             # Pa, 0–65.5 MPa
        - { binds: slew.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: torso_sensors
      id: 0x182
      direction: rx
      signals:
        - { binds: torso.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: torso.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: torso.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: l_shoulder_yaw_sensors
      id: 0x183
      direction: rx
      signals:
        - { binds: l_shoulder_yaw.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: l_shoulder_yaw.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: l_shoulder_yaw.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: l_shoulder_pitch_sensors
      id: 0x184
      direction: rx
      signals:
        - { binds: l_shoulder_pitch.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: l_shoulder_pitch.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: l_shoulder_pitch.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: l_elbow_sensors
      id: 0x185
      direction: rx
      signals:
        - { binds: l_elbow.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: l_elbow.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: l_elbow.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: l_wrist_pitch_sensors
      id: 0x186
      direction: rx
      signals:
        - { binds: l_wrist_pitch.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: l_wrist_pitch.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: l_wrist_pitch.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: l_wrist_roll_sensors
      id: 0x187
      direction: rx
      signals:
        - { binds: l_wrist_roll.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: l_wrist_roll.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: l_wrist_roll.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: r_shoulder_yaw_sensors
      id: 0x188
      direction: rx
      signals:
        - { binds: r_shoulder_yaw.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: r_shoulder_yaw.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: r_shoulder_yaw.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: r_shoulder_pitch_sensors
      id: 0x189
      direction: rx
      signals:
        - { binds: r_shoulder_pitch.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: r_shoulder_pitch.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: r_shoulder_pitch.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: r_elbow_sensors
      id: 0x18A
      direction: rx
      signals:
        - { binds: r_elbow.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: r_elbow.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: r_elbow.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: r_wrist_pitch_sensors
      id: 0x18B
      direction: rx
      signals:
        - { binds: r_wrist_pitch.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: r_wrist_pitch.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: r_wrist_pitch.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: r_wrist_roll_sensors
      id: 0x18C
      direction: rx
      signals:
        - { binds: r_wrist_roll.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: r_wrist_roll.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: r_wrist_roll.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: valves_slew_torso
      id: 0x201
      direction: tx
      signals:                    # spool command −1 … 1 as ±32767 (scale 1/32767)
        - { binds: slew.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: slew.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: torso.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: torso.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
    - name: valves_l_shoulder_yaw_l_shoulder_pitch
      id: 0x202
      direction: tx
      signals:
        - { binds: l_shoulder_yaw.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: l_shoulder_yaw.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: l_shoulder_pitch.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: l_shoulder_pitch.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
    - name: valves_l_elbow_l_wrist_pitch
      id: 0x203
      direction: tx
      signals:
        - { binds: l_elbow.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: l_elbow.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: l_wrist_pitch.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: l_wrist_pitch.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
    - name: valves_l_wrist_roll_r_shoulder_yaw
      id: 0x204
      direction: tx
      signals:
        - { binds: l_wrist_roll.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: l_wrist_roll.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_shoulder_yaw.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_shoulder_yaw.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
    - name: valves_r_shoulder_pitch_r_elbow
      id: 0x205
      direction: tx
      signals:
        - { binds: r_shoulder_pitch.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_shoulder_pitch.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_elbow.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_elbow.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
    - name: valves_r_wrist_pitch_r_wrist_roll
      id: 0x206
      direction: tx
      signals:
        - { binds: r_wrist_pitch.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_wrist_pitch.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_wrist_roll.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: r_wrist_roll.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
