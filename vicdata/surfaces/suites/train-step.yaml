# train-step: a 1 cm step up, then a 2 cm step up (sharp edges), at three training frictions.
name: train-step-mu0.15
patches:
- {length: 0.8, friction: 0.15}
- {length: 0.9, friction: 0.15, offset: 0.01}
- {length: 1.3, friction: 0.15, offset: 0.03}
---
name: train-step-mu0.25
patches:
- {length: 0.8, friction: 0.25}
- {length: 0.9, friction: 0.25, offset: 0.01}
- {length: 1.3, friction: 0.25, offset: 0.03}
---
name: train-step-mu0.45
patches:
- {length: 0.8, friction: 0.45}
- {length: 0.9, friction: 0.45, offset: 0.01}
- {length: 1.3, friction: 0.45, offset: 0.03}
