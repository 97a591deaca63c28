# DSA380, measured parameters at 1600 mm working height [S: seed 004]. Seed 004 numbers
# the head m3, upper frame m2, lower frame m1 (k_i, c_i: the element below mass i).
# Uplift: seed 004 iterates the lifting forces until the mean contact force equals the
# measured mean, 132.71 / 157.67 / 192.39 N at 250 / 300 / 350 km/h. Here the total
# lift_force static + a v^2 + b v + c passes exactly through those three measured means:
# static = 78.42 N (seed 004's 250 km/h static force) and a, b, c solve the 3x3 system
# a v^2 + b v + c = mean(v) - 78.42 at the three speeds (tests/workbench/test_model.py
# checks this). That makes the total *lift force* equal the measured means; the mean *contact*
# force comes out lower by the lower-frame spring's k1 x rise (3.3-6.0 N on the
# datong-xian-like line), so the seed-004 studies override a, b, c to hold the measured
# means (docs/FINDINGS.md). Between and beyond those speeds the law is an interpolation.
name: dsa380
head: {mass: 7.94, stiffness: 6650.0, damping: 85.31}
upper_frame: {mass: 8.22, stiffness: 13181.0, damping: 11.90}
lower_frame: {mass: 5.90, stiffness: 74.0, damping: 67.41}
lift_force:
  static: 78.42
  applied_to: lower_frame
  aero: {a: 0.001952, b: -0.5744, c: 75.89}
