# heldout-rock: 16 rock-like walls from terrain seeds 1000-1015 (training: 0-7) with frictions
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

---
name: heldout-rock-4
procedural:
  kind: rock
  seed: 1004
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-5
procedural:
  kind: rock
  seed: 1005
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-6
procedural:
  kind: rock
  seed: 1006
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-7
procedural:
  kind: rock
  seed: 1007
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-8
procedural:
  kind: rock
  seed: 1008
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-9
procedural:
  kind: rock
  seed: 1009
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-10
procedural:
  kind: rock
  seed: 1010
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-11
procedural:
  kind: rock
  seed: 1011
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-12
procedural:
  kind: rock
  seed: 1012
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-13
procedural:
  kind: rock
  seed: 1013
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-14
procedural:
  kind: rock
  seed: 1014
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

---
name: heldout-rock-15
procedural:
  kind: rock
  seed: 1015
  frictions: [0.2, 0.35, 0.5, 0.7, 0.8]
  friction_switch_s: 4.0
  offset_std: 0.01
  tilt_deg_std: 5.0
  length: 3.0

