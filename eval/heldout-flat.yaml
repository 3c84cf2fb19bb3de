# heldout-flat expanded to explicit patches (vicdata surfaces_to_yaml); the suite is vicdata/surfaces/suites/heldout-flat.yaml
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
---
name: heldout-flat-4
patches:
- length: 0.6461
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.408
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4875
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6769
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5064
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6225
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-5
patches:
- length: 0.7957
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3484
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4982
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.403
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5702
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6061
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-6
patches:
- length: 0.3202
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3614
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7822
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3694
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3959
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4608
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.618
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-7
patches:
- length: 0.5388
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5514
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5456
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3383
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7948
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3836
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-8
patches:
- length: 0.6161
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.359
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4201
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3379
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7469
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5206
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-9
patches:
- length: 0.7207
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.675
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5996
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3973
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5519
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5713
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-10
patches:
- length: 0.5562
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6563
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4199
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7382
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6513
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-11
patches:
- length: 0.3847
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.553
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6838
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3546
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7844
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4235
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-12
patches:
- length: 0.7221
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6993
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3385
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5482
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4309
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4564
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-13
patches:
- length: 0.3754
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3724
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5298
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7994
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3852
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3226
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5441
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-14
patches:
- length: 0.3711
  friction: 0.08
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5167
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6042
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6226
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5567
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7463
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-flat-15
patches:
- length: 0.6019
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5721
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3004
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3589
  friction: 0.7
  offset: 0.0
  tilt_deg: 0.0
- length: 0.5049
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.4087
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.3752
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
