# heldout-rock: rock-like walls from terrain seeds 1000-1003 (training: 0-7) with frictions
# {0.2, 0.35, 0.5, 0.7, 0.8}, none of which appears in training.
name: heldout-rock-0
procedural:
  kind: rock
  seed: 1000
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: heldout-rock-1
procedural:
  kind: rock
  seed: 1001
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: heldout-rock-2
procedural:
  kind: rock
  seed: 1002
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: heldout-rock-3
procedural:
  kind: rock
  seed: 1003
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
