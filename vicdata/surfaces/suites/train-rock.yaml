# train-rock: rock-like walls (continuous piecewise-planar profile, tilted normals),
# the study's rock frictions {0.1 ... 0.9} re-drawn every 4 s of travel. Terrain seeds 0-7.
name: train-rock-0
procedural:
  kind: rock
  seed: 0
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: train-rock-1
procedural:
  kind: rock
  seed: 1
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: train-rock-2
procedural:
  kind: rock
  seed: 2
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: train-rock-3
procedural:
  kind: rock
  seed: 3
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: train-rock-4
procedural:
  kind: rock
  seed: 4
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: train-rock-5
procedural:
  kind: rock
  seed: 5
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: train-rock-6
procedural:
  kind: rock
  seed: 6
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
---
name: train-rock-7
procedural:
  kind: rock
  seed: 7
  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0
