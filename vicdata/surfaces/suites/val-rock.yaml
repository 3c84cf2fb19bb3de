# Validation walls (val-rock): the training family's frictions and step heights, new terrain seeds
# 300-307 (no held-out wall, friction or step height). Used to choose teachers, students and
# checkpoints (research/probes/teacher_validation.py, finetune --select-surfaces); never reported as
# held-out results.
name: val-rock-0
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 300
  length: 3.0
---
name: val-rock-1
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 301
  length: 3.0
---
name: val-rock-2
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 302
  length: 3.0
---
name: val-rock-3
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 303
  length: 3.0
---
name: val-rock-4
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 304
  length: 3.0
---
name: val-rock-5
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 305
  length: 3.0
---
name: val-rock-6
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 306
  length: 3.0
---
name: val-rock-7
procedural:
  kind: rock
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  seed: 307
  length: 3.0
