# heldout-flat: flat heterogeneous walls with frictions {0.08, 0.2, 0.35, 0.5, 0.7}, none of
# which appears in any training suite; wall seeds 100-103 (training uses 0-7).
name: heldout-flat-0
procedural:
  kind: flat
  seed: 100
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: heldout-flat-1
procedural:
  kind: flat
  seed: 101
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: heldout-flat-2
procedural:
  kind: flat
  seed: 102
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0
---
name: heldout-flat-3
procedural:
  kind: flat
  seed: 103
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0
