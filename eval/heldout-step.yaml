# heldout-step: the held-out suite expanded to explicit patches (generated from
# vicdata/surfaces/suites/heldout-step.yaml; a test checks they agree). See eval/README.md.
name: heldout-step-a
patches:
- length: 0.8
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.9
  friction: 0.2
  offset: 0.005
  tilt_deg: 0.0
- length: 1.3
  friction: 0.2
  offset: 0.02
  tilt_deg: 0.0
---
name: heldout-step-b
patches:
- length: 0.8
  friction: 0.35
  offset: 0.0075
  tilt_deg: 0.0
- length: 0.9
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 1.3
  friction: 0.35
  offset: 0.015
  tilt_deg: 0.0
---
name: heldout-step-c
patches:
- length: 0.8
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.9
  friction: 0.5
  offset: 0.015
  tilt_deg: 0.0
- length: 1.3
  friction: 0.5
  offset: 0.02
  tilt_deg: 0.0
