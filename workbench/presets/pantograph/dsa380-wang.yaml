# DSA380, another reading [P: Wang, Liu et al., IEEE Trans.]: 70 N static plus the
# aerodynamic law 0.00095 v^2 + 0.0017 v - 0.2 (v in km/h).
name: dsa380-wang
head: {mass: 7.12, stiffness: 9430.0, damping: 0.0}
upper_frame: {mass: 6.0, stiffness: 14100.0, damping: 0.0}
lower_frame: {mass: 5.8, stiffness: 0.1, damping: 70.0}
lift_force:
  static: 70.0
  applied_to: lower_frame
  aero: {a: 0.00095, b: 0.0017, c: -0.2}
