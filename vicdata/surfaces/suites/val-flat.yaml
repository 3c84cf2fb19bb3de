# Validation walls (val-flat): the training family's frictions and step heights, new terrain seeds
# 300-307 (no held-out wall, friction or step height). Used to choose teachers, students and
# checkpoints (research/probes/teacher_validation.py, finetune --select-surfaces); never reported as
# held-out results.
name: val-flat-0
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 300
  length: 3.0
---
name: val-flat-1
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 301
  length: 3.0
---
name: val-flat-2
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 302
  length: 3.0
---
name: val-flat-3
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 303
  length: 3.0
---
name: val-flat-4
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 304
  length: 3.0
---
name: val-flat-5
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 305
  length: 3.0
---
name: val-flat-6
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 306
  length: 3.0
---
name: val-flat-7
procedural:
  kind: flat
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  seed: 307
  length: 3.0
