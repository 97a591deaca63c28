# Real lines (issue 13), the recommended setting: as studies/dsa380_irregular.yaml (same line,
# inputs and steps), for the workbench's seed-004 recommendation instead of the DSA380.
#
# From studies/dsa380_irregular.yaml: how much a random contact-wire irregularity and car-body motion change
# sigma of the DSA380 on the seed-004 line (the model of studies/dsa380_recommend.yaml: 14
# spans of the Datong-Xi'an-like line, refitted lift-force law, analysis spans 5-11, modal solver).
# studies/dsa380_irregular_recommended.yaml runs the same for the workbench's seed-004
# recommendation; docs/FINDINGS.md, "Real lines", compares the two.
#
# Nominal inputs (10 realisations of each, operation.realisations; docs/PHYSICS.md, "Real lines"):
# - contact-wire irregularity: random, rms 2 mm, wavelengths 2-55 m (dropper spacing to one
#   span), spatial PSD ~ n^-2 (ISO 8608 waviness 2, chosen: no published contact-wire PSD with
#   its coefficients is at hand; Song et al., Railway Eng. Sci. 29 (2021) 350, measured such
#   random height deviations on Norwegian lines and model them by a PSD). 2 mm rms is a choice
#   of the order of contact-wire height tolerances (a few mm), not a measured value.
# - car-body motion at the pantograph base: random, rms 1 mm, flat displacement PSD over
#   0.5-3 Hz (body bounce and pitch); that is 0.17 m/s^2 rms vertical acceleration, the
#   order of a good ride (EN 12299 comfort scale), also a choice.
# One at a time: each rms times 0.005 (the input practically off) and times 2.
# 3 speeds x (1 + 2 x 2) = 15 design points x 10 realisations = 150 runs; each change is paired
# (variant and nominal on the same realisations) and carries its 95 % interval.
schema: 1
name: dsa380_irregular_recommended
kind: oat
description: the seed-004 recommendation (workbench) on the seed-004 line with a random contact-wire irregularity and car-body motion
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:
    catenary.spans.count: 14
    pantograph.lift_force.aero.a: 0.002084    # refitted lift-force law (studies/dsa380_recommend.yaml)
    pantograph.lift_force.aero.b: -0.6270
    pantograph.lift_force.aero.c: 84.08
    # the workbench's seed-004 recommendation (docs/FINDINGS.md, seed 004, "Recommendation")
    pantograph.upper_frame.mass: 8.00       # m2
    pantograph.lower_frame.mass: 5.90       # m1
    pantograph.head.stiffness: 14000.0      # k3
    pantograph.upper_frame.stiffness: 8000.0  # k2
    pantograph.lower_frame.stiffness: 200.0   # k1
    pantograph.head.damping: 14.29          # c3
    pantograph.upper_frame.damping: 0.0     # c2
    pantograph.lower_frame.damping: 240.0   # c1
    catenary.irregularity: [{kind: random, rms: 0.002, wavelength_min: 2.0, wavelength_max: 55.0, seed: 1}]
    pantograph.base_motion: [{kind: random, rms: 0.001, frequency_min: 0.5, frequency_max: 3.0, seed: 2}]
    operation.realisations: 10
speeds_kmh: [250, 300, 350]
analysis: {spans: [5, 11]}
solver: {kind: modal, element_length: 1.0, stop_after_window: true}
objective: {output: std}
outputs: [std, mean, max, min]
parameters:
  - {path: catenary.irregularity.0.rms}
  - {path: pantograph.base_motion.0.rms}
options: {steps: [-0.995, 1.0]}
execution: {jobs: 2}
