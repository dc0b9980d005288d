# Co-design of the knee and hip parallel springs with the sit-to-stand duration
# (exoopt.optimise.codesign): how much supplied energy do springs on the seed 001
# drives save, and how does that depend on the deflection the spring can take?
#
# The path is seed 001's simplified sigmoid sit-to-stand as in
# configs/sit_to_stand_crutch.yaml, run uniformly in time; a 60 kg user
# (feasible with the seed's drives) with a 15 % crutch. At each duration the
# energy is minimised twice, with k = 0 and with the spring rate and balance
# point of each drive free (|phi - phi0| <= max_deflection at every sample),
# and once more with the duration free. The knee swings 1.45 rad and the hip
# 1.70 rad, so with the seed's 0.7 rad deflection one balance point cannot
# span the motion and the optimum is k = 0; larger deflections let the spring
# carry gravity.
study: sit_to_stand_codesign
description: Knee and hip parallel springs optimised with the sit-to-stand duration vs the spring deflection limit
subject: {height: 1.80, mass: 60.0, sex: male}
seed: 0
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
  balance: cop
  x_balance: 0.08        # [m] ahead of the ankle
  crutch_fraction: 0.15
  n_samples: 321
  topp_gridpoints: 100
  drives:
    motor:               # seed 001 Table 2 and Section 3.2: EC90 flat + 50:1 harmonic drive
      gear_ratio: 50
      torque_constant: 0.136
      resistance: 0.29
      current_limit: 8.0     # [A] -> 54.4 N m at the joint
      speed_limit: 4.4       # [rad/s]
    nominal_torque: 49.4     # [N m]
  timing:
    shape: fixed
    duration_factors: [1.3, 1.8, 2.5, 3.5]
    n_samples: 81
  codesign:
    enabled: true
    max_deflection: 0.7      # [rad], swept below
    duration_factors: [1.0, 1.3, 1.8, 2.5, 3.5]
    objective: energy
    n_starts: 4
sweep:
  task.codesign.max_deflection: [0.7, 0.9, 1.1]
