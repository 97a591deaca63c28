# Seed 004 procedure, small: Gray-coded GA + grid descent on the DSA380 at 300 km/h, eight
# parameters with seed 004's bounds and segments (15 for masses/stiffnesses, 7 for
# dampings), the uplift calibrated so the mean contact force stays at 140 N, EN 50367
# window, sigma <= 0.3 Fm and no contact loss. Seed 004 used 100 individuals x 20
# generations on 20 spans; raise population/generations for a real answer.
schema: 1
kind: optimise
description: DSA380 joint optimisation, seed 004 procedure (reduced)
model:
  catenary: en50318-2002
  pantograph: dsa380
  overrides: {catenary.spans.count: 4}
speeds_kmh: [300]
solver: {element_length: 1.0, time_step: 0.002}
objective: {output: std, pantograph: leading}
calibration: {path: pantograph.lift_force.static, target_mean: 140.0, tolerance: 1.0}
parameters:
  - {path: pantograph.upper_frame.mass, bounds: [5, 20], segments: 15}
  - {path: pantograph.lower_frame.mass, bounds: [3, 20], segments: 15}
  - {path: pantograph.head.stiffness, bounds: [4000, 14000], segments: 15}
  - {path: pantograph.upper_frame.stiffness, bounds: [8000, 20000], segments: 15}
  - {path: pantograph.lower_frame.stiffness, bounds: [0, 200], segments: 15}
  - {path: pantograph.head.damping, bounds: [0, 100], segments: 7}
  - {path: pantograph.upper_frame.damping, bounds: [0, 50], segments: 7}
  - {path: pantograph.lower_frame.damping, bounds: [10, 240], segments: 7}
options:
  ga: {population: 16, generations: 4, seed: 1}
  descent: {enabled: true, max_iterations: 5}
  constraints: {en50367: true, std_ratio: 0.3, contact_loss: true}
execution: {jobs: 2}
