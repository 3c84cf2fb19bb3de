# heldout-flat: 16 flat heterogeneous walls with frictions {0.08, 0.2, 0.35, 0.5, 0.7}, none of
# which appears in any training suite; wall seeds 100-115 (training uses 0-7).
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

---
name: heldout-flat-4
procedural:
  kind: flat
  seed: 104
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-5
procedural:
  kind: flat
  seed: 105
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-6
procedural:
  kind: flat
  seed: 106
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-7
procedural:
  kind: flat
  seed: 107
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-8
procedural:
  kind: flat
  seed: 108
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-9
procedural:
  kind: flat
  seed: 109
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-10
procedural:
  kind: flat
  seed: 110
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-11
procedural:
  kind: flat
  seed: 111
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-12
procedural:
  kind: flat
  seed: 112
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-13
procedural:
  kind: flat
  seed: 113
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-14
procedural:
  kind: flat
  seed: 114
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

---
name: heldout-flat-15
procedural:
  kind: flat
  seed: 115
  frictions: [0.08, 0.2, 0.35, 0.5, 0.7]
  patch_length: [0.3, 0.8]
  length: 3.0

