# Metro pantograph with a flexible collector strip [S: seed 001, Tables 5-7]: the metro-3mass
# chain with the strip's first five vertical modes (116, 339, 653, 1005, 1431 Hz, seed 001
# Table 6, simulation; the laboratory gave 121, 334, 659, 1016, 1450 Hz). Each mode's shape is
# 1 at the contact point; its modal mass is a part of the head's 11 kg. Participation factors
# are not in seed 001: each mode keeps the default 1 (its modal mass lumped at the contact point).
# Resolving these modes needs a time step well below 1/(20 f): at the default 1 ms they act
# as (nearly) static compliances in series with the contact (docs/PHYSICS.md, "Real lines").
name: metro-3mass-flexible-head
head:
  mass: 11.0
  stiffness: 13300.0
  damping: 0.0
  modes:   # modal masses uncertain (not in seed 001: a few kg of strip, ~half of it per mode, chosen); damping of modes 1, 4, 5 uncertain (1 %, chosen)
    - {frequency: 116.0, modal_mass: 1.5, damping_ratio: 0.01}
    - {frequency: 339.0, modal_mass: 1.0, damping_ratio: 0.0105}    # seed 001 Table 7, original strip
    - {frequency: 653.0, modal_mass: 0.8, damping_ratio: 0.0039}    # seed 001 Table 7, original strip
    - {frequency: 1005.0, modal_mass: 0.6, damping_ratio: 0.01}
    - {frequency: 1431.0, modal_mass: 0.5, damping_ratio: 0.01}
upper_frame: {mass: 10.0, stiffness: 7540.0, damping: 0.0}
lower_frame: {mass: 12.0, stiffness: 3500.0, damping: 120.0}
lift_force: {static: 120.0, applied_to: lower_frame}   # F0 not printed in seed 001: 120 N (uncertain)
