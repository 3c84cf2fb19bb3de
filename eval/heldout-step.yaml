# heldout-step expanded to explicit patches (vicdata surfaces_to_yaml); the suite is vicdata/surfaces/suites/heldout-step.yaml
name: heldout-step-0
patches:
- length: 0.8656
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.612
  friction: 0.2
  offset: 0.015
  tilt_deg: 0.0
- length: 0.8294
  friction: 0.2
  offset: 0.03
  tilt_deg: 0.0
- length: 0.8205
  friction: 0.2
  offset: 0.035
  tilt_deg: 0.0
---
name: heldout-step-1
patches:
- length: 0.8147
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7953
  friction: 0.2
  offset: -0.0075
  tilt_deg: 0.0
- length: 0.8736
  friction: 0.2
  offset: -0.015
  tilt_deg: 0.0
- length: 0.8079
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-step-2
patches:
- length: 0.7775
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.9263
  friction: 0.2
  offset: 0.015
  tilt_deg: 0.0
- length: 0.7202
  friction: 0.2
  offset: 0.02
  tilt_deg: 0.0
- length: 0.7761
  friction: 0.2
  offset: 0.0125
  tilt_deg: 0.0
---
name: heldout-step-3
patches:
- length: 0.7377
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.635
  friction: 0.2
  offset: -0.0075
  tilt_deg: 0.0
- length: 0.7268
  friction: 0.2
  offset: 0.0075
  tilt_deg: 0.0
- length: 0.9449
  friction: 0.2
  offset: 0.0125
  tilt_deg: 0.0
---
name: heldout-step-4
patches:
- length: 0.9248
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.8474
  friction: 0.5
  offset: 0.015
  tilt_deg: 0.0
- length: 0.6041
  friction: 0.5
  offset: 0.03
  tilt_deg: 0.0
- length: 0.6807
  friction: 0.5
  offset: 0.035
  tilt_deg: 0.0
---
name: heldout-step-5
patches:
- length: 0.6912
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.9292
  friction: 0.35
  offset: -0.0075
  tilt_deg: 0.0
- length: 0.7675
  friction: 0.35
  offset: -0.015
  tilt_deg: 0.0
- length: 0.6541
  friction: 0.35
  offset: -0.01
  tilt_deg: 0.0
---
name: heldout-step-6
patches:
- length: 0.7554
  friction: 0.35
  offset: 0.0
  tilt_deg: 0.0
- length: 0.9988
  friction: 0.35
  offset: -0.0075
  tilt_deg: 0.0
- length: 0.9566
  friction: 0.35
  offset: -0.0025
  tilt_deg: 0.0
- length: 0.6428
  friction: 0.35
  offset: 0.0025
  tilt_deg: 0.0
---
name: heldout-step-7
patches:
- length: 0.7979
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.9536
  friction: 0.2
  offset: 0.005
  tilt_deg: 0.0
- length: 0.9245
  friction: 0.2
  offset: -0.0025
  tilt_deg: 0.0
- length: 0.7918
  friction: 0.2
  offset: 0.0125
  tilt_deg: 0.0
---
name: heldout-step-8
patches:
- length: 0.8728
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.683
  friction: 0.5
  offset: -0.0075
  tilt_deg: 0.0
- length: 0.9706
  friction: 0.5
  offset: -0.0025
  tilt_deg: 0.0
- length: 0.916
  friction: 0.5
  offset: 0.0125
  tilt_deg: 0.0
---
name: heldout-step-9
patches:
- length: 0.8335
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.8746
  friction: 0.5
  offset: 0.005
  tilt_deg: 0.0
- length: 0.6555
  friction: 0.5
  offset: -0.0025
  tilt_deg: 0.0
- length: 0.8964
  friction: 0.5
  offset: 0.0025
  tilt_deg: 0.0
---
name: heldout-step-10
patches:
- length: 0.8735
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.766
  friction: 0.2
  offset: -0.0075
  tilt_deg: 0.0
- length: 0.6062
  friction: 0.2
  offset: -0.015
  tilt_deg: 0.0
- length: 0.8265
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
---
name: heldout-step-11
patches:
- length: 0.751
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6839
  friction: 0.2
  offset: 0.015
  tilt_deg: 0.0
- length: 0.7298
  friction: 0.2
  offset: 0.0075
  tilt_deg: 0.0
- length: 0.9981
  friction: 0.2
  offset: 0.0225
  tilt_deg: 0.0
---
name: heldout-step-12
patches:
- length: 0.718
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7929
  friction: 0.2
  offset: 0.015
  tilt_deg: 0.0
- length: 0.6693
  friction: 0.2
  offset: 0.02
  tilt_deg: 0.0
- length: 0.656
  friction: 0.2
  offset: 0.0125
  tilt_deg: 0.0
- length: 0.8539
  friction: 0.2
  offset: 0.005
  tilt_deg: 0.0
---
name: heldout-step-13
patches:
- length: 0.8822
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.7618
  friction: 0.2
  offset: 0.015
  tilt_deg: 0.0
- length: 0.7584
  friction: 0.2
  offset: 0.02
  tilt_deg: 0.0
- length: 0.9341
  friction: 0.2
  offset: 0.035
  tilt_deg: 0.0
---
name: heldout-step-14
patches:
- length: 0.7685
  friction: 0.2
  offset: 0.0
  tilt_deg: 0.0
- length: 0.6194
  friction: 0.2
  offset: 0.005
  tilt_deg: 0.0
- length: 0.7874
  friction: 0.2
  offset: 0.02
  tilt_deg: 0.0
- length: 0.9306
  friction: 0.2
  offset: 0.0125
  tilt_deg: 0.0
---
name: heldout-step-15
patches:
- length: 0.6184
  friction: 0.5
  offset: 0.0
  tilt_deg: 0.0
- length: 0.9978
  friction: 0.5
  offset: -0.0075
  tilt_deg: 0.0
- length: 0.8094
  friction: 0.5
  offset: -0.015
  tilt_deg: 0.0
- length: 0.6311
  friction: 0.5
  offset: -0.0225
  tilt_deg: 0.0
