# Seed 001 (Penzlin et al. 2021) Section 3.3: how much crutch support does a
# wearer of the L2EXO-PE need to stand up, and how fast may they stand?
#
# Motion: the seed's simplified sigmoid sit-to-stand (Eqs. 3-4 without the
# lean term), with representative parameters (the seed does not print its
# fit; exoopt.motion.sigmoid.SEED001_REPRESENTATIVE). The crutch force
# acts vertically at the shoulder (Eq. 8), as a fraction of the subject's
# body weight. The unactuated ankle holds the feet's static centre of
# pressure 8 cm ahead of the ankle (mid-foot; seed: "the zero moment point
# ... at a specific point in the support polygon of the feet"): with a
# crutch the feet carry only W - F_c and push at
# x_cop = (W x_cog - F_c x_shoulder) / (W - F_c), not at the COG
# (quasi-static: inertial terms neglected, the seed's "static center of
# gravity"); without a crutch it is the COG of Eq. 5. Both legs are
# lumped; each knee and hip drive carries half the lumped torque.
study: sit_to_stand_crutch
description: Sit-to-stand torques, fastest feasible timing and timing front vs crutch support and user mass
subject: {height: 1.80, mass: 78.0, sex: male}
# Per leg, as configs/hip_pea_gait.yaml (seed 001 actuator masses; frame split
# assumed). The foot plate stays on the floor in sit-to-stand and is not moved.
exoskeleton:
  - {segment: thigh, mass: 3.0, position: 0.0, inertia: 0.004, note: "hip CPEA (seed 001), on the hip axis"}
  - {segment: thigh, mass: 2.6, position: 0.43, inertia: 0.003, note: "knee RA (seed 001), l2 = 430 mm"}
  - {segment: thigh, mass: 1.0, position: 0.20, inertia: 0.015, note: thigh link and shell (assumed)}
  - {segment: shank, mass: 0.8, position: 0.20, inertia: 0.010, note: shank link and shell (assumed)}
  - {segment: foot, mass: 0.6, position: 0.0, note: foot plate and ankle joint (assumed)}
task:
  kind: sit_to_stand
  direction: sit_to_stand
  simplified: true
  window: 3.2            # [s]
  balance: cop           # the ankle holds the feet's centre of pressure (cog: the whole-body COG)
  x_balance: 0.08        # [m] ahead of the ankle
  crutch_fraction: 0.0   # swept below
  n_samples: 321
  topp_gridpoints: 100
  drives:
    motor:               # seed 001 Table 2 and Section 3.2: EC90 flat + 50:1 harmonic drive
      gear_ratio: 50
      torque_constant: 0.136
      resistance: 0.29
      current_limit: 8.0     # [A] -> 54.4 N m at the joint
      speed_limit: 4.4       # [rad/s]
    nominal_torque: 49.4     # [N m], the seed's 82 kg argument
  timing:
    shape: fixed             # path fixed: TOPP-RA is the exact fast end of the front
    duration_factors: [1.3, 1.8, 2.5, 3.5]
    n_samples: 81
sweep:
  task.crutch_fraction: [0.0, 0.1, 0.2, 0.3, 0.4]
  subject.mass: [60.0, 70.0, 80.0, 90.0, 100.0]
