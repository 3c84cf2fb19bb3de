# heldout-flat: the held-out suite expanded to explicit patches (generated from
# vicdata/surfaces/suites/heldout-flat.yaml; a test checks they agree). See eval/README.md.
name: heldout-flat-0
patches:
- length: 0.5983
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4444
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7868
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5982
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7552
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-1
patches:
- length: 0.4797
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6924
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4472
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7614
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4821
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7866
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-2
patches:
- length: 0.593
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7119
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6424
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5319
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5824
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-3
patches:
- length: 0.4122
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.391
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7288
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3518
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6308
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6506
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
