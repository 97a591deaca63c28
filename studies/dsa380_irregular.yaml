# Real lines (issue 13): how much a random contact-wire irregularity and car-body motion change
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
name: dsa380_irregular
kind: oat
description: DSA380 on the seed-004 line with a random contact-wire irregularity and car-body motion
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:
    catenary.spans.count: 14
    pantograph.lift_force.aero.a: 0.002084    # refitted lift-force law (studies/dsa380_recommend.yaml)
    pantograph.lift_force.aero.b: -0.6270
    pantograph.lift_force.aero.c: 84.08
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
