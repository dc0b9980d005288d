# Seed 000 (Glowinski et al. 2021): hydraulic hip, knee and ankle cylinders of a lower-limb
# exoskeleton; where to pin them, and which catalogue cylinder to buy.
#
# Seed set-up: 1.75 m, 80 kg man, squat to stand in 1 s sampled in 100 steps, standing at the
# end with the trunk inclined 16 deg (Section 3). The seed prints no start angles: phi1 = 17 deg
# reproduces its shank COM travel (0.072 m), the knee (90 deg) is assumed, and the hip (89 deg)
# then reproduces its trunk COM travel (0.28 m); see exoopt.optimise.mounting_setup.
# Angle mapping: seed theta_a, theta_k, theta_h = phi1 (shank inclination), phi2 (knee flexion),
# phi3 (hip flexion). Both legs are lumped; each leg has its own three cylinders.
# The seed assigns frame masses to the segments but gives no figures, so none are added here;
# the cylinders' own masses (catalogue) are lumped at their pins and move with the mounting.
study: hydraulic_squat_mounts
description: Seed 000 squat to stand - cylinder mounting points and catalogue choice
subject: {height: 1.75, mass: 80.0, sex: male}
task:
  kind: hydraulic_squat
  motion:
    start_deg: {ankle: 17.0, knee: 90.0, hip: 89.0}
    end_deg: {ankle: 0.0, knee: 0.0, hip: 16.0}
    duration: 1.0
    n_samples: 100
    check_factor: 10        # limits verified (and refined) on 1000 samples
  cylinders: {ankle: HC25-12-100, knee: HC25-12-100, hip: HC25-12-100}
  bounds:                   # [m]; along: from the joint into the segment; across: anterior (foot: up)
    ankle: {lower: {along: [0.04, 0.16], across: [-0.06, 0.04]}, upper: {along: [0.12, 0.36], across: [-0.10, 0.10]}}
    knee:  {lower: {along: [0.04, 0.20], across: [-0.08, 0.08]}, upper: {along: [0.10, 0.36], across: [-0.08, 0.08]}}
    hip:   {lower: {along: [0.08, 0.30], across: [-0.08, 0.08]}, upper: {along: [0.04, 0.20], across: [-0.12, 0.12]}}
  legs: 2
  min_transmission_angle_deg: 20.0   # lever angle kept in [20, 160] deg (seed Section 2.2: not 0 or 180)
  supply_pressure_mpa: 16.0
  objectives: [peak_force, peak_pressure, energy]
  pareto: {primary: peak_force, secondary: energy, points: 8}
  catalogue: true
  catalogue_objective: peak_pressure
  multistart: 8
seed: 0
