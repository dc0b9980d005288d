# Seed 001 (Penzlin et al. 2021) gait study: which parallel spring at the hip?
#
# Task model: swing_leg. In the seed's treadmill experiment the wearer walked as
# passively as he could while carrying his own weight, so the hip drive mostly
# moved the leg and the exoskeleton: measured hip peaks were 15-27 N m, against
# about 67 N m for a 78 kg person's full walking hip moment. The swing-leg model
# (hip pinned, thigh + shank + foot + exoskeleton parts moved by the drives over
# the whole cycle, no ground reaction) is the model of that experiment.
study: hip_pea_gait
description: Hip clutched parallel spring for seed 001's subject at the three Table 3 speeds
subject: {height: 1.80, mass: 78.0, sex: male}
# Per leg. Actuator masses from seed 001 Sections 2.2-2.3 (CPEA 3.0 kg at the
# hip, RA 2.6 kg at the knee: 2 x 3.0 + 2 x 2.6 = 11.2 kg of actuators); the
# frame masses are assumed (the seed gives 6.0 kg of frame in all, not its split).
exoskeleton:
  - {segment: thigh, mass: 3.0, position: 0.0, inertia: 0.004, note: "hip CPEA (seed 001), on the hip axis"}
  - {segment: thigh, mass: 2.6, position: 0.43, inertia: 0.003, note: "knee RA (seed 001), l2 = 430 mm"}
  - {segment: thigh, mass: 1.0, position: 0.20, inertia: 0.015, note: thigh link and shell (assumed)}
  - {segment: shank, mass: 0.8, position: 0.20, inertia: 0.010, note: shank link and shell (assumed)}
  - {segment: shank, mass: 0.6, position: 0.43, note: foot plate and ankle joint (assumed)}
task:
  kind: gait
  model: swing_leg
  joint: hip
  speed: 0.31
  n_samples: 500
  motor:            # seed 001 Table 2 and Section 3.2: EC90 flat + 50:1 harmonic drive
    gear_ratio: 50
    torque_constant: 0.136
    resistance: 0.29
    efficiency: 1.0
    current_limit: 8.0
    speed_limit: 4.4
    viscous_friction: 1.6   # seed 001 Section 3.2: linearised gearbox friction at rated operation
  spring:
    mode: free
    rate_bounds: [0.0, 200.0]
    max_deflection: 0.7
  objectives: [peak_torque, rms_power, step_energy]
  pareto: {points: 12}
sweep:
  task.speed: [0.19, 0.31, 0.42]
  task.spring.mode: [free, catalogue]
