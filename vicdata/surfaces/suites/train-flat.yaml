# train-flat: flat heterogeneous walls, the study's training frictions {0.05 ... 0.62}.
# Eight walls of 0.3-0.8 m patches, friction drawn per patch (never twice in a row).
name: train-flat-0
procedural:
  kind: flat
  seed: 0
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: train-flat-1
procedural:
  kind: flat
  seed: 1
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: train-flat-2
procedural:
  kind: flat
  seed: 2
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: train-flat-3
procedural:
  kind: flat
  seed: 3
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: train-flat-4
procedural:
  kind: flat
  seed: 4
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: train-flat-5
procedural:
  kind: flat
  seed: 5
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: train-flat-6
procedural:
  kind: flat
  seed: 6
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: train-flat-7
procedural:
  kind: flat
  seed: 7
  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]
  patch_length: [0.3, 0.8]
  length: 3.0
