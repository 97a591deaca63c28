# Seed 002 (Pombo, Ambrosio, Pereira): +-10 % one at a time on every parameter of the
# Faiveley CX lumped-mass pantograph (static force, three masses, three springs, three
# dampers) at 250, 300 and 350 km/h; every contact-force statistic compared with nominal.
#
# Stand-in catenary: seed 002 ran the SNCF LN2 catenary (1.2 km straight track) but prints
# none of its parameters, so the validated EN 50318:2002 reference catenary (10 x 60 m,
# preset en50318-2002) stands in; statistics over its two middle spans (EN 50318 practice).
# Seed 002 numbers bodies 1 (car body) .. 4 (head): m2 = lower_frame, m3 = upper_frame,
# m4 = head; k/c 1-2 = lower_frame (to the car body), 2-3 = upper_frame, 3-4 = head.
# 3 speeds x (1 + 10 x 2) = 63 runs; about 2 minutes on 2 cores (docs/FINDINGS.md).
# FE named: docs/FINDINGS.md's numbers are FE's; solver auto would run these 63 runs on one
# catenary on the modal solver (docs/PERFORMANCE.md).
schema: 1
name: cx_oat
kind: oat
description: Faiveley CX, +-10 % one at a time at 250/300/350 km/h (seed 002)
model:
  catenary: en50318-2002
  pantograph: cx
speeds_kmh: [250, 300, 350]
solver: {kind: fe, stop_after_window: true}
objective: {output: std}
parameters:
  - {path: pantograph.lift_force.static}          # F_static 170 N
  - {path: pantograph.lower_frame.mass}       # m2 4.8 kg
  - {path: pantograph.upper_frame.mass}       # m3 4.63 kg
  - {path: pantograph.head.mass}              # m4 8.5 kg
  - {path: pantograph.lower_frame.stiffness}  # k1-2 1 N/m
  - {path: pantograph.upper_frame.stiffness}  # k2-3 5400 N/m
  - {path: pantograph.head.stiffness}         # k3-4 6045 N/m
  - {path: pantograph.lower_frame.damping}    # c1-2 32 N s/m
  - {path: pantograph.upper_frame.damping}    # c2-3 5 N s/m
  - {path: pantograph.head.damping}           # c3-4 10 N s/m
options: {steps: [-0.1, 0.1]}
execution: {jobs: 2}
