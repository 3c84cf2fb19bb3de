# heldout-step: 16 stepped walls, steps of 0.5 cm and 1.5 cm up and 0.75 cm down (training: 1 cm
# and 2 cm up) every 0.6-1.0 m, at one held-out friction per wall (0.2 / 0.35 / 0.5); seeds 200-215.
name: heldout-step-0
procedural:
  kind: step
  seed: 200
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-1
procedural:
  kind: step
  seed: 201
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-2
procedural:
  kind: step
  seed: 202
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-3
procedural:
  kind: step
  seed: 203
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-4
procedural:
  kind: step
  seed: 204
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-5
procedural:
  kind: step
  seed: 205
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-6
procedural:
  kind: step
  seed: 206
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-7
procedural:
  kind: step
  seed: 207
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-8
procedural:
  kind: step
  seed: 208
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-9
procedural:
  kind: step
  seed: 209
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-10
procedural:
  kind: step
  seed: 210
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-11
procedural:
  kind: step
  seed: 211
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-12
procedural:
  kind: step
  seed: 212
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-13
procedural:
  kind: step
  seed: 213
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-14
procedural:
  kind: step
  seed: 214
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

---
name: heldout-step-15
procedural:
  kind: step
  seed: 215
  frictions: [0.2, 0.35, 0.5]
  steps: [0.005, 0.015, -0.0075]
  patch_length: [0.6, 1.0]
  length: 3.0

