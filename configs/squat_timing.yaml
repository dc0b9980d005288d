# Seed 000 (Glowinski et al. 2021) Section 2.2: squat-to-stand with quintic
# joint trajectories (1 s, 100 samples), ending with the trunk inclined 16 deg,
# driven by seed 001's knee and hip drives. How fast may the wearer rise, and
# which duration costs least energy (copper losses make slow rises costly)?
#
# The squat (knee 1.75 rad, hip 1.40 rad) is representative: seed 000 prints
# no angles. Its ankle angle puts the COG over the same point as in the final
# standing posture. Current limit 8 A (seed 001's setting) against 14.4 A
# (the gearbox's 98 N m; the seed notes the motor allows ~2x overload).
study: squat_timing
description: Squat-to-stand fastest timing and the duration / energy / peak-torque front
subject: {height: 1.75, mass: 80.0, sex: male}   # seed 000's user
exoskeleton:
  - {segment: thigh, mass: 3.0, position: 0.0, inertia: 0.004, note: "hip CPEA (seed 001), on the hip axis"}
  - {segment: thigh, mass: 2.6, position: 0.42, inertia: 0.003, note: "knee RA (seed 001), at the knee of a 1.75 m subject"}
  - {segment: thigh, mass: 1.0, position: 0.20, inertia: 0.015, note: thigh link and shell (assumed)}
  - {segment: shank, mass: 0.8, position: 0.20, inertia: 0.010, note: shank link and shell (assumed)}
task:
  kind: squat_timing
  start: [1.75, 1.40]        # squat knee, hip flexion [rad]
  end: [0.0, 0.0, 0.279]     # standing ankle, knee, hip [rad]; 0.279 rad = 16 deg trunk
  duration: 1.0              # [s], seed 000
  n_samples: 100             # seed 000
  crutch_fraction: 0.0
  topp_gridpoints: 100
  drives:
    motor: {gear_ratio: 50, torque_constant: 0.136, resistance: 0.29, current_limit: 8.0, speed_limit: 4.4}
  timing:
    duration_factors: [1.3, 1.8, 2.5, 3.5]
    n_samples: 81
sweep:
  task.crutch_fraction: [0.0, 0.3]
  task.drives.motor.current_limit: [8.0, 14.4]
