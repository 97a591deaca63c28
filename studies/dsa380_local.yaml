# Seed 004 Fig. 4 (Wu et al. 2022): change of sigma when each of the nine DSA380 parameters
# moves by +-1 % alone, at 250/300/350 km/h, on the stitched Datong-Xi'an-like catenary.
# Claim to check: the head mass m3 changes sigma about 3x more than any other parameter.
#
# Model: presets datong-xian-like (20 spans x 55 m; linear masses, EI, dropper positions and
# steady-arm mass are not printed in seed 004 and are this workbench's choices, marked in the
# preset) and dsa380 (measured parameters; lift-force law through the measured mean forces).
# Seed 004 uses 20 spans at 300/350 km/h (analysis spans 10-16 and 10-15) and 17 spans at
# 250 km/h (spans 8-12); one study has one line, so all speeds use 20 spans and the analysis
# section spans 10-15 (supports 9..15, 0-based), the run ending one span after it.
# FE solver, 0.5 m elements, dt 1 ms (converged for EN 50318, docs/VALIDATION.md).
# 3 speeds x (1 + 2 x 9) = 57 runs.
# Uplift: the dsa380 preset's law static + a v^2 + b v + c passes through the measured mean
# contact forces, but the lower-frame spring (74 N/m) takes k1 x rise off the contact force,
# so the nominal mean lands 3-6 N low. Seed 004 iterates the lifting forces until the mean
# equals the measured one, once, for the DSA380 (section 3.2); here a, b, c are refitted
# once so the nominal DSA380 does (132.59 / 157.50 / 192.18 N against 132.71 / 157.67 /
# 192.39 N, docs/FINDINGS.md), and the law is then held for every design, as seed 004 holds
# the lifting forces (section 4.1).
# FE named: docs/FINDINGS.md's numbers are FE's; solver auto would run these 57 runs on one
# catenary on the modal solver (docs/PERFORMANCE.md).
schema: 1
name: dsa380_local
kind: local
description: DSA380 +-1 % sensitivities on the Datong-Xi'an-like stitched catenary (seed 004 Fig. 4)
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:
    pantograph.lift_force.aero.a: 0.002084    # refitted lift-force law (see above)
    pantograph.lift_force.aero.b: -0.6270
    pantograph.lift_force.aero.c: 84.08
speeds_kmh: [250, 300, 350]
analysis: {spans: [9, 15]}
solver: {kind: fe, stop_after_window: true}
objective: {output: std}
outputs: [std, mean, max, min]
parameters:
  - {path: pantograph.head.mass}              # m3
  - {path: pantograph.upper_frame.mass}       # m2
  - {path: pantograph.lower_frame.mass}       # m1
  - {path: pantograph.head.stiffness}         # k3
  - {path: pantograph.upper_frame.stiffness}  # k2
  - {path: pantograph.lower_frame.stiffness}  # k1
  - {path: pantograph.head.damping}           # c3
  - {path: pantograph.upper_frame.damping}    # c2
  - {path: pantograph.lower_frame.damping}    # c1
options: {step: 0.01}
execution: {jobs: 2}
