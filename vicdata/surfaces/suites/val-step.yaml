# Validation walls (val-step): the training family's frictions and step heights, new terrain seeds
# 300-307 (no held-out wall, friction or step height). Used to choose teachers, students and
# checkpoints (research/probes/teacher_validation.py, finetune --select-surfaces); never reported as
# held-out results.
name: val-step-0
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 300
  length: 3.0
---
name: val-step-1
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 301
  length: 3.0
---
name: val-step-2
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 302
  length: 3.0
---
name: val-step-3
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 303
  length: 3.0
---
name: val-step-4
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 304
  length: 3.0
---
name: val-step-5
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 305
  length: 3.0
---
name: val-step-6
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 306
  length: 3.0
---
name: val-step-7
procedural:
  kind: step
  frictions: [0.15, 0.25, 0.45]
  steps: [0.01, 0.02]
  patch_length: [0.6, 1.0]
  seed: 307
  length: 3.0
