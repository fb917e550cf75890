# concern: a sample counter with a scale: it is a raw count (unsigned, scale 1, offset 0)
# expect: 461:20
# rig4 — the 4-DOF hydraulic manipulator test rig of the paper
# (paper/independent-metering-arc-lugre.md, section 5): swing, boom, arm and
# bucket, each driven by one double-acting cylinder with independent metering
# (two proportional valves per cylinder), 10 MPa constant supply, 300 Hz
# control on a cRIO, joint encoders and pressure sensors on both chambers.
#
# The paper does not publish the rig's geometry, masses or component data.
# Every value below is therefore either taken from the paper (marked "paper"),
# a typical value of the named component class ("datasheet class"), a textbook
# rule of thumb, or "chosen so that ...". Mounting geometries were sized with a
# sweep of x(q) and J_h = dx/dq over the joint limits; the resulting
# pin-to-pin ranges are quoted next to each cylinder.
#
# Sign conventions: swing turns about +z (counter-clockwise seen from above).
# Boom, arm and bucket turn about −y, so by the right-hand rule a positive
# angle lifts a link that points along +x (q = 0: boom horizontal, arm and
# bucket in line with their parent link).
name: rig4
description: >-
  The paper's 4-DOF independent-metering hydraulic manipulator test rig
  (swing, boom, arm, bucket): 10 MPa constant supply, 300 Hz control.

control:
  rate: 300 Hz                    # paper: "control frequency being 300 Hz" (NI cRIO)

gravity: [0, 0, -9.81]            # base z points up

joints:
  # ---------------------------------------------------------------- swing
  - name: swing
    # on the fixed base
    kind: revolute
    axis: [0, 0, 1]               # vertical slewing axis
    origin: { xyz: [0, 0, 0.30 m], rpy: [0, 0, 0] }   # chosen: slewing ring on a 0.3 m pedestal
    limits: [-0.2 rad, 1.2 rad]   # chosen so that Set 1 (0.2 → 0.81 rad, paper) and
                                  # Set 2 (0.5 rad ± 20°) fit with ≥ 0.15 rad to spare
    velocity_limit: 0.8 rad/s     # chosen: ~1.5× the fastest experiment (0.52 rad/s in set2)
    link:                         # turret with the valve block: a 0.45 × 0.40 × 0.35 m box
      mass: 60 kg                 # chosen: steel turret of a lab-scale rig (links 10–80 kg)
      com: [0.05 m, 0, 0.15 m]
      inertia:                    # solid box m(b²+c²)/12 about the COM
        ixx: 1.41 kg*m^2          # 60·(0.40² + 0.35²)/12
        iyy: 1.625 kg*m^2         # 60·(0.45² + 0.35²)/12
        izz: 1.81 kg*m^2          # 60·(0.45² + 0.40²)/12

  # ----------------------------------------------------------------- boom
  - name: boom
    parent: swing
    kind: revolute
    axis: [0, -1, 0]              # positive q raises the boom
    origin: { xyz: [0.15 m, 0, 0.35 m], rpy: [0, 0, 0] }   # boom foot pin on the turret
    limits: [-20 deg, 60 deg]     # chosen: typical lab-excavator boom range
    velocity_limit: 0.6 rad/s     # chosen: ~2× the set1 boom move
    link:                         # 1.2 m box-section boom, 0.10 × 0.15 m section
      mass: 45 kg                 # chosen: lab-scale rig (links 10–80 kg)
      com: [0.55 m, 0, 0.03 m]    # slightly towards the foot (cylinder lugs, foot casting)
      inertia:                    # slender box m(L²+h²)/12 etc.
        ixx: 0.122 kg*m^2         # 45·(0.10² + 0.15²)/12
        iyy: 5.48 kg*m^2          # 45·(1.2² + 0.15²)/12
        izz: 5.44 kg*m^2          # 45·(1.2² + 0.10²)/12

  # ------------------------------------------------------------------ arm
  - name: arm
    parent: boom
    kind: revolute
    axis: [0, -1, 0]              # positive q unfolds the arm upwards
    origin: { xyz: [1.2 m, 0, 0], rpy: [0, 0, 0] }   # boom tip pin (boom length 1.2 m)
    limits: [-110 deg, -20 deg]   # chosen: arm hangs below the boom line, 90° range
    velocity_limit: 0.6 rad/s     # chosen: ~2× the set1 arm move
    link:                         # 0.9 m arm (stick), 0.08 × 0.12 m section
      mass: 25 kg                 # chosen: lab-scale rig (links 10–80 kg)
      com: [0.40 m, 0, 0.02 m]
      inertia:
        ixx: 0.0433 kg*m^2        # 25·(0.08² + 0.12²)/12
        iyy: 1.717 kg*m^2         # 25·(0.9² + 0.12²)/12
        izz: 1.701 kg*m^2         # 25·(0.9² + 0.08²)/12

  # --------------------------------------------------------------- bucket
  - name: bucket
    parent: arm
    kind: revolute
    axis: [0, -1, 0]              # positive q opens (dumps) the bucket
    origin: { xyz: [0.9 m, 0, 0], rpy: [0, 0, 0] }   # arm tip pin (arm length 0.9 m)
    limits: [-90 deg, 30 deg]     # chosen: 120° bucket range, reachable by the four-bar below
    velocity_limit: 0.8 rad/s     # chosen: ~2× the fastest bucket experiment
    link:                         # small bucket, 0.30 × 0.35 × 0.25 m box
      mass: 12 kg                 # chosen: lab-scale rig (links 10–80 kg)
      com: [0.15 m, 0, -0.08 m]
      inertia:
        ixx: 0.185 kg*m^2         # 12·(0.35² + 0.25²)/12
        iyy: 0.1525 kg*m^2        # 12·(0.30² + 0.25²)/12
        izz: 0.2125 kg*m^2        # 12·(0.30² + 0.35²)/12

cylinders:
  # Dead volumes: cylinder end volume (~10–20 mL) + valve-block passages + hose.
  # 1/2" hose (ID 12.7 mm) holds 0.127 L/m, 3/8" hose (ID 9.5 mm) 0.071 L/m.
  # Leakage: internal cross-piston leakage of a cylinder with PTFE/elastomer seals
  # is small; 1e-13 m³/(s·Pa) gives 0.06 L/min at 10 MPa (textbook order).

  - joint: swing
    bore: 50 mm                   # datasheet class: ISO 6020/2 50/28 cylinder
    rod: 28 mm
    stroke: 240 mm                # chosen so that the 1.4 rad range uses 210 mm with 15 mm to spare at each end
    dead_volume: { head: 0.10 L, rod: 0.09 L }   # ~0.6 m of 1/2" hose + block + end volume
    # Swing cylinder with a rack meshing with the slewing-ring gear, pitch radius
    # 150 mm: x = x0 + r·q. With retracted_length omitted (0), x is the piston
    # position itself: y(q) = 0.045 + 0.15·q = 15 mm … 225 mm over [-0.2, 1.2] rad
    # (stroke 240 mm: 15 mm margin at both ends); J_h = 0.15 m/rad constant.
    mounting: { rack_pinion: { radius: 0.15 m, x0: 0.045 m } }
    leakage: 1e-13 m^3/(s*Pa)

  - joint: boom
    bore: 63 mm                   # datasheet class: 63/35 (DESIGN §4 example)
    rod: 35 mm
    stroke: 360 mm
    retracted_length: 515 mm      # = stroke + 155 mm dead length (clevises, piston, gland): plausible
    dead_volume: { head: 0.15 L, rod: 0.12 L }   # ~1 m of 1/2" hose + block + end volume
    # Base pivot low on the turret 0.26 m from the boom foot pin, rod pivot on the
    # boom 0.75 m out along it, angle 46.5° between the two arms at q = 0: q + φ = 26.5° … 106.5° over the limits,
    # x = 530.2 … 860.7 mm, piston y = 15.2 … 345.7 mm (14 mm margin at both ends),
    # J_h = 0.164 … 0.260 m/rad, no dead point.
    mounting: { triangle: { a: 0.26 m, b: 0.75 m, phi: 46.5 deg } }
    leakage: 1e-13 m^3/(s*Pa)

  - joint: arm
    bore: 50 mm                   # datasheet class: 50/28
    rod: 28 mm
    stroke: 300 mm
    retracted_length: 481 mm      # = stroke + 181 mm dead length
    dead_volume: { head: 0.14 L, rod: 0.12 L }   # hoses run along the boom (~1.5 m of 3/8")
    # Base pivot on the boom 0.66 m from the arm pin, rod pivot on the arm 0.195 m
    # from it, φ = 136.7°: q + φ = 26.7° … 116.7°, x = 493.6 … 767.6 mm,
    # y = 12.6 … 286.6 mm (12.6 / 13.4 mm margins), J_h = 0.117 … 0.195 m/rad.
    mounting: { triangle: { a: 0.66 m, b: 0.195 m, phi: 136.7 deg } }
    leakage: 1e-13 m^3/(s*Pa)

  - joint: bucket
    bore: 40 mm                   # datasheet class: 40/22
    rod: 22 mm
    stroke: 250 mm
    retracted_length: 444 mm      # = stroke + 194 mm dead length
    dead_volume: { head: 0.11 L, rod: 0.10 L }   # hoses along boom and arm (~1.5 m of 3/8")
    # Excavator bucket linkage, coordinates in the arm's x-z plane (first entry
    # along the arm, second along +z, origin on the bucket pin; with axis −y a
    # positive q turns counter-clockwise in this plane as the formula assumes).
    # Cylinder base on top of the arm 0.2 m from the arm pin, rocker (side link)
    # pivot on the arm 0.14 m behind the bucket pin, H-link to the bucket lug
    # 0.1 m from the bucket pin. Sweep over [-90°, 30°]: assembles everywhere
    # (normalised half-chord² ≥ 0.57, far from the toggle position),
    # x = 459.0 … 679.4 mm, y = 15.0 … 235.4 mm (15 / 14.6 mm margins),
    # J_h = −0.121 … −0.074 m/rad (extending the cylinder curls the bucket).
    mounting:
      four_bar:
        cylinder_base: [-0.70 m, 0.19 m]
        rocker_pivot: [-0.14 m, 0]
        rocker: 0.215 m
        coupler: 0.22 m
        crank: 0.10 m
        crank_phi: 87 deg
        branch: 1
    leakage: 1e-13 m^3/(s*Pa)
    valves:                       # smaller valve: the bucket needs < 4 L/min, and a
                                  # smaller valve gives finer flow resolution
      rated_flow: 12 L/min        # datasheet class: NG6 proportional valve, 12 L/min at 35 bar
      rated_drop: 35 bar
      bandwidth: 70 Hz            # smaller spools are a little faster
      damping: 0.7

hydraulics:
  supply: { constant_pressure: 10 MPa }   # paper: "supply pressure of 10 MPa"
  tank: 0.2 MPa                  # return-line back pressure through the return filter (typ. 0.1–0.3 MPa)
  bulk_modulus: 0.8 GPa          # effective β of mineral oil with rubber hoses and a little
                                 # entrained air (textbook 0.7–1.0 GPa; pure oil ~1.5 GPa)
  valves:                        # per metering edge, two edges per cylinder
    rated_flow: 25 L/min         # datasheet class: NG6 proportional valve, 25 L/min at 35 bar
    rated_drop: 35 bar
    bandwidth: 60 Hz             # datasheet class: −90° phase at 50–80 Hz for NG6 proportional valves
    damping: 0.7                 # typical second-order fit of a spool step response
    saturation: 1.0              # full spool stroke available
    deadband: 0                  # overlap compensated in the valve amplifier
    laminar_drop: 0.5 bar        # regularization band of the orifice law (DESIGN §5)

# Joint-space LuGre friction (paper eq. 3). Cylinder friction of seals and
# guides is of the order of 200–600 N Coulomb (+30–40 % breakaway) for 40–63 mm
# bores, bristle stiffness ~1e6 N/m, damping ~1e4 N·s/m, viscous ~2–4e3 N·s/m;
# mapped to the joint with J_h² (stiffness, damping) and J_h (forces) at
# mid-range leverage. Stribeck velocities are a few mm/s at the rod.
friction:
  swing:                          # J_h = 0.15 m/rad; slewing ring and rack add to the seal friction
    lugre:
      sigma0: 4e4 N*m/rad         # ≈ 1.8e6 N/m · 0.15²
      sigma1: 250 N*m*s/rad       # ≈ 1.1e4 N·s/m · 0.15²
      sigma2: 100 N*m*s/rad       # ≈ 4.4e3 N·s/m · 0.15² (incl. slewing ring drag)
      static: 90 N*m              # 600 N breakaway · 0.15 m
      coulomb: 65 N*m             # 430 N · 0.15 m
      stribeck: 0.02 rad/s        # 3 mm/s at the rack
  boom:                           # J_h ≈ 0.22 m/rad mid-range
    lugre:
      sigma0: 8e4 N*m/rad         # ≈ 1.65e6 N/m · 0.22²
      sigma1: 500 N*m*s/rad
      sigma2: 150 N*m*s/rad
      static: 130 N*m             # ≈ 590 N · 0.22 m
      coulomb: 95 N*m             # ≈ 430 N · 0.22 m
      stribeck: 0.015 rad/s       # 3.3 mm/s at the rod
  arm:                            # J_h ≈ 0.16 m/rad mid-range
    lugre:
      sigma0: 4e4 N*m/rad         # ≈ 1.6e6 N/m · 0.16²
      sigma1: 300 N*m*s/rad
      sigma2: 80 N*m*s/rad
      static: 70 N*m              # ≈ 440 N · 0.16 m
      coulomb: 50 N*m             # ≈ 310 N · 0.16 m
      stribeck: 0.02 rad/s
  bucket:                         # |J_h| ≈ 0.1 m/rad mid-range
    lugre:
      sigma0: 1.5e4 N*m/rad       # ≈ 1.5e6 N/m · 0.1²
      sigma1: 100 N*m*s/rad
      sigma2: 30 N*m*s/rad
      static: 32 N*m              # 320 N · 0.1 m (smaller seals)
      coulomb: 24 N*m             # 240 N · 0.1 m
      stribeck: 0.03 rad/s

sensors:
  encoder_noise: 1e-4 rad         # paper: "noises of the angle encoder is set as 1e-4 rad"
  encoder_resolution: 4.79e-5 rad # datasheet class: 17-bit absolute encoder, 2π/2¹⁷
  pressure_noise: 10 kPa          # datasheet class: 25 MPa transmitter, 0.04 % FS noise

uncertainty:
  # Boxes for the estimators (DESIGN §6.6): friction 0.4×–2.5× nominal (covers
  # the plant's friction_scale 1.2 and seal wear), β 0.4–1.4 GPa (covers the
  # plant's 0.85 × 0.8 = 0.68 GPa and hot/aerated oil), joint disturbance
  # ± roughly the gravity torque of the payload plus model errors, flow
  # disturbance ± 0.5 L/min (≈ 8× the modelled leakage at full pressure).
  joints:
    swing:
      sigma0: { min: 1.6e4 N*m/rad, max: 1e5 N*m/rad }
      sigma1: { min: 100 N*m*s/rad, max: 625 N*m*s/rad }
      sigma2: { min: 40 N*m*s/rad, max: 250 N*m*s/rad }
      disturbance: { min: -150 N*m, nominal: 0 N*m, max: 150 N*m }  # no gravity about z; hose drag, tilt
      bulk_modulus_head: { min: 0.4 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.5 L/min, nominal: 0 L/min, max: 0.5 L/min }
      flow_disturbance_rod: { min: -0.5 L/min, nominal: 0 L/min, max: 0.5 L/min }
      delta_force: 20 N*m         # time-varying part: chosen ≈ 30 % of Coulomb friction
      delta_flow: 0.2 L/min
    boom:
      sigma0: { min: 3.2e4 N*m/rad, max: 2e5 N*m/rad }
      sigma1: { min: 200 N*m*s/rad, max: 1250 N*m*s/rad }
      sigma2: { min: 60 N*m*s/rad, max: 375 N*m*s/rad }
      disturbance: { min: -400 N*m, nominal: 0 N*m, max: 400 N*m }  # 8 kg payload at ~2.3 m reach ≈ 180 N·m, ×2
      bulk_modulus_head: { min: 0.4 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.5 L/min, nominal: 0 L/min, max: 0.5 L/min }
      flow_disturbance_rod: { min: -0.5 L/min, nominal: 0 L/min, max: 0.5 L/min }
      delta_force: 40 N*m
      delta_flow: 0.2 L/min
    arm:
      sigma0: { min: 1.6e4 N*m/rad, max: 1e5 N*m/rad }
      sigma1: { min: 120 N*m*s/rad, max: 750 N*m*s/rad }
      sigma2: { min: 32 N*m*s/rad, max: 200 N*m*s/rad }
      disturbance: { min: -250 N*m, nominal: 0 N*m, max: 250 N*m }  # payload at ~1.2 m ≈ 95 N·m, ×2.5
      bulk_modulus_head: { min: 0.4 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.5 L/min, nominal: 0 L/min, max: 0.5 L/min }
      flow_disturbance_rod: { min: -0.5 L/min, nominal: 0 L/min, max: 0.5 L/min }
      delta_force: 25 N*m
      delta_flow: 0.2 L/min
    bucket:
      sigma0: { min: 6e3 N*m/rad, max: 3.75e4 N*m/rad }
      sigma1: { min: 40 N*m*s/rad, max: 250 N*m*s/rad }
      sigma2: { min: 12 N*m*s/rad, max: 75 N*m*s/rad }
      disturbance: { min: -60 N*m, nominal: 0 N*m, max: 60 N*m }    # payload at ~0.25 m ≈ 20 N·m, ×3
      bulk_modulus_head: { min: 0.4 GPa, max: 1.4 GPa }
      bulk_modulus_rod: { min: 0.4 GPa, max: 1.4 GPa }
      flow_disturbance_head: { min: -0.3 L/min, nominal: 0 L/min, max: 0.3 L/min }
      flow_disturbance_rod: { min: -0.3 L/min, nominal: 0 L/min, max: 0.3 L/min }
      delta_force: 10 N*m
      delta_flow: 0.1 L/min
  plant:                          # the simulated "true" rig differs from the model:
    payload:                      # an unmodelled load in the bucket
      joint: bucket
      mass: 8 kg                  # chosen: a bucket of soil or a test mass (5–10 kg)
      com: [0.25 m, 0, -0.05 m]   # inside the bucket, beyond its COM
    bulk_modulus_scale: 0.85      # true β = 0.68 GPa: warmer oil / more air than assumed
    friction_scale: 1.2           # seals 20 % stiffer than identified
    extra_leakage: 5e-14 m^3/(s*Pa)  # +50 % internal leakage (worn seal)

controller:
  variant: c1_lugre               # paper: C1, adaptive robust control with LuGre compensation
  # Gains: none are given here. DESIGN §6.8's rule (core/src/arc/design.rs;
  # `hydrac check` prints every designed gain with the dead times, inertia and
  # stiffness it came from) designs them for the 1-period latency, and the
  # joint_gains below are `hydrac tune`'s refinement of the rule over set1/set2
  # on the true plant, two drawn plants and the true plant with the softest
  # oil of the boxes (0.4 GPa); each value's comment gives its start (the
  # rule's value) and the factor the tuner applied (docs/gains.md).
  joint_gains:                    # hydrac tune: cost 1.044 → 0.638 (288 evaluations)
    swing:
      k1: 1.7589e1 1/s                        # start 8.863e0 × 1.98
      k2: 6.6831e2 N*m*s/rad                  # start 1.491e3 × 0.45
      k2s: 1.6708e2 N*m*s/rad                 # start 3.728e2 × 0.45
      k_force: 5.1737e1 1/s                   # start 1.721e1 × 3.01
      k_pressure: 3.4429e1 1/s                # start 3.443e1, kept
      gamma1: 8.2591e-3                       # start 8.259e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 3.1502e4                   # start 1.321e4 × 2.38
      gamma_pressure: 2.9634e2                # start 2.963e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 8.6555e6               # start 9.190e6 × 0.94
      k_integral: 7.7341e1                    # start 1.964e1 × 3.94
    boom:
      k1: 2.0626e1 1/s                        # start 1.598e1 × 1.29
      k2: 3.4618e3 N*m*s/rad                  # start 2.946e3 × 1.18
      k2s: 8.6546e2 N*m*s/rad                 # start 7.366e2 × 1.18
      k_force: 3.3782e1 1/s                   # start 1.721e1 × 1.96
      k_pressure: 3.4429e1 1/s                # start 3.443e1, kept
      gamma1: 1.4716e-2                       # start 1.472e-2, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 2.3084e4                   # start 4.709e4 × 0.49
      gamma_pressure: 2.9634e2                # start 2.963e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 1.0875e7               # start 1.123e7 × 0.97
      k_integral: 1.0636e2                    # start 6.387e1 × 1.67
    arm:
      k1: 2.7008e1 1/s                        # start 2.172e1 × 1.24
      k2: 8.0810e2 N*m*s/rad                  # start 5.454e2 × 1.48
      k2s: 2.0202e2 N*m*s/rad                 # start 1.363e2 × 1.48
      k_force: 1.0364e1 1/s                   # start 1.721e1 × 0.60
      k_pressure: 3.4429e1 1/s                # start 3.443e1, kept
      gamma1: 7.4036e-3                       # start 7.404e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 1.2117e4                   # start 1.185e4 × 1.02
      gamma_pressure: 2.9634e2                # start 2.963e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 8.0088e6               # start 7.237e6 × 1.11
      k_integral: 1.8236e2                    # start 1.179e2 × 1.55
    bucket:
      k1: 3.9512e1 1/s                        # start 3.055e1 × 1.29
      k2: 1.6921e1 N*m*s/rad                  # start 2.703e1 × 0.63
      k2s: 4.2303e0 N*m*s/rad                 # start 6.758e0 × 0.63
      k_force: 3.2404e0 1/s                   # start 1.833e1 × 0.18
      k_pressure: 3.6661e1 1/s                # start 3.666e1, kept
      gamma1: 1.9055e-3                       # start 1.905e-3, kept
      gamma2: 0.0000e0                        # start 0.000e0, kept
      gamma_force: 1.9041e3                   # start 1.143e3 × 1.67
      gamma_pressure: 3.3601e2                # start 3.360e2, kept
      gamma_mismatch: 0.0000e0                # start 0.000e0, kept
      coupling_weight: 6.0945e6               # start 4.542e6 × 1.34
      k_integral: 3.9031e2                    # start 2.333e2 × 1.67
  offside_pressure: 1.5 MPa       # p_c: enough back-pressure to avoid cavitation on overrunning
                                  # loads, low enough to save energy (typ. 1–2 MPa)
  mode_hysteresis: 300 N          # ΔF: ≈ 20–50 % of F0 = (A_i − A_o)·p_c (570 N bucket … 1440 N boom)
  mode_dwell: 0.05 s              # ≈ 15 control periods between mode switches
  min_pressure_drop: 0.5 MPa      # Δp_min of the flow-to-spool inversion (DESIGN §6.5 default)
  velocity_estimator:
    bandwidth: 30 Hz              # 2nd-order tracking differentiator: 1e-4 rad encoder noise at
                                  # 300 Hz gives ≈ σ_q·√(T·ω³/4ζ) ≈ 0.008 rad/s rms velocity
                                  # noise; below rate/6 = 50 Hz. Its lag 2ζ/ω ≈ 9.5 ms sits in
                                  # every velocity loop. Closed loop (hydrac-runtime sim, C1,
                                  # swing, before the swing's k_force/γ_F override): 25 Hz →
                                  # set1 e_max 0.61 mrad / ITAE 0.039, set2 0.60 mrad / 0.045;
                                  # 30 Hz → 0.79 / 0.042 and 0.49 / 0.032 (the sine gained
                                  # more than the P2P lost). With the override 25 Hz is worse
                                  # in both sets: set1 0.54 / 0.029, set2 0.57 / 0.043 against
                                  # 0.52 / 0.030 and 0.45 / 0.030 at 30 Hz.
    damping: 0.9
  adaptation:
    # Only D_Fn adapts; the LuGre σ's and β keep their nominal values (their
    # boxes above still bound the robust design and other variants). Adapting
    # β (as until this stop) drove β̂ wrong on the sweep's soft-oil plants:
    # run 12 (β 0.40 GPa) boom / arm / bucket e_max 9.5 / 10.7 / 12.1 mrad,
    # without it 1.8 / 1.8 / 0.8.
    # Measured in closed loop with this plant (unmodelled 8 kg payload, 1e-4 rad
    # encoder): adapting σ0/σ2 roughly doubled the swing's e_max (start-up
    # transient of the estimates while the ramp-in excites them weakly), and
    # σ1 is not identifiable at all here (its regressor, the bristle rate ż,
    # is non-zero only in sub-milliradian pre-sliding and ran to its bound).
    parameters: [disturbance]
    initial_covariance: 10        # Γ0 in box-normalized units
    forgetting: 0.998             # time constant 1/((1−λ)·300 Hz) ≈ 1.7 s
    covariance_bound: 1000        # ρ_M = 100 Γ0
    regressor_filter: 10 Hz       # ω_f of H_f = ω_f²/(s+ω_f)²: below the encoder-noise band

experiments:
  set1:
    description: >-
      Paper Set 1: slow point-to-point swing 0.2 → 0.81 rad at 0.43 rad/s
      (starting, accelerating, constant speed, decelerating), dwell, return,
      repeated; the other joints move point-to-point at the same time.
    duration: 20 s                # DESIGN §7: ~20 s
    seed: 1
    joints:
      swing:
        point_to_point: { from: 0.2 rad, to: 0.81 rad, v_max: 0.43 rad/s, a_max: 0.6 rad/s^2, dwell: 1.5 s }   # paper values; a_max chosen for a ~0.7 s ramp
      boom:
        point_to_point: { from: 0.0 rad, to: 0.35 rad, v_max: 0.25 rad/s, a_max: 0.5 rad/s^2, dwell: 1.5 s }
      arm:
        point_to_point: { from: -1.4 rad, to: -1.0 rad, v_max: 0.25 rad/s, a_max: 0.5 rad/s^2, dwell: 1.5 s }
      bucket:
        point_to_point: { from: -0.8 rad, to: 0.0 rad, v_max: 0.4 rad/s, a_max: 0.8 rad/s^2, dwell: 1.5 s }
  set2:
    description: >-
      Paper Set 2: "20 sin(1.5t)" read as a 20° sine at 1.5 rad/s around a
      mid angle of the swing, with a smooth ramp-in; the other joints follow
      smaller sines at the same time.
    duration: 20 s
    seed: 2
    joints:
      swing:
        sine: { center: 0.5 rad, amplitude: 20 deg, omega: 1.5 rad/s, ramp_in: 3 s }   # 0.151 … 0.849 rad, peak 0.524 rad/s
      boom:
        sine: { center: 0.35 rad, amplitude: 8 deg, omega: 1.0 rad/s, ramp_in: 3 s }
      arm:
        sine: { center: -1.15 rad, amplitude: 10 deg, omega: 1.2 rad/s, phase: 90 deg, ramp_in: 3 s }
      bucket:
        sine: { center: -0.5 rad, amplitude: 15 deg, omega: 1.5 rad/s, phase: 45 deg, ramp_in: 3 s }

rig:
  interface: can0
  sensor_timeout: 10 ms           # 3 control periods at 300 Hz
  limits:
    max_pressure: 14 MPa          # port relief setting class: above the 10 MPa supply, since the rod side
                                  # of an overrunning load may intensify above supply
    joint_margin: 2 deg           # stop 2° inside the joint limits
  fault_reaction: close_valves    # DESIGN §8: both valves closed, the load is held
  # CANopen-style map: sensor nodes 1–4 send TPDO1 (0x181–0x184), the valve
  # amplifiers receive RPDO1 (0x201, 0x202), the operator console sends a
  # high-priority status frame, and the controller sends a heartbeat that the
  # valve amplifiers' watchdog expects. Little-endian (Intel) signals. Each
  # sensor frame carries an 8-bit rolling sample counter (as a J1939 message
  # counter): the driver counts the sensor periods between two samples from it,
  # so a late host that reads several samples at once sees no false jump, and a
  # sensor node repeating an old sample goes stale.
  frames:
    - name: operator_status
      id: 0x050                   # low id = high bus priority for the stop signal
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
    - name: swing_sensors
      id: 0x181
      direction: rx
      signals:
        - { binds: swing.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }     # rad, ±8.39 rad
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }                            # sample index, +1 per period, wraps at 256
        - { binds: swing.head_pressure, start_bit: 32, length: 16, scale: 1000 }             # Pa, 0–65.5 MPa
        - { binds: swing.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: boom_sensors
      id: 0x182
      direction: rx
      signals:
        - { binds: boom.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8, scale: 0.5 }
        - { binds: boom.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: boom.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: arm_sensors
      id: 0x183
      direction: rx
      signals:
        - { binds: arm.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: arm.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: arm.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: bucket_sensors
      id: 0x184
      direction: rx
      signals:
        - { binds: bucket.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }
        - { binds: rig.sample_counter, start_bit: 24, length: 8 }
        - { binds: bucket.head_pressure, start_bit: 32, length: 16, scale: 1000 }
        - { binds: bucket.rod_pressure, start_bit: 48, length: 16, scale: 1000 }
    - name: valves_swing_boom
      id: 0x201
      direction: tx
      signals:                    # spool command −1 … 1 as ±32767 (scale 1/32767)
        - { binds: swing.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: swing.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: boom.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: boom.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
    - name: valves_arm_bucket
      id: 0x202
      direction: tx
      signals:
        - { binds: arm.head_valve, start_bit: 0, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: arm.rod_valve, start_bit: 16, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: bucket.head_valve, start_bit: 32, length: 16, signed: true, scale: 3.051850947599719e-5 }
        - { binds: bucket.rod_valve, start_bit: 48, length: 16, signed: true, scale: 3.051850947599719e-5 }
