# heldout-step: step heights 0.5 cm and 1.5 cm up and 0.75 cm down (training: 1 cm and 2 cm up),
# at held-out frictions 0.2 / 0.35 / 0.5.
name: heldout-step-a
patches:
- {length: 0.8, friction: 0.2}
- {length: 0.9, friction: 0.2, offset: 0.005}
- {length: 1.3, friction: 0.2, offset: 0.02}
---
name: heldout-step-b
patches:
- {length: 0.8, friction: 0.35, offset: 0.0075}
- {length: 0.9, friction: 0.35, offset: 0.0}
- {length: 1.3, friction: 0.35, offset: 0.015}
---
name: heldout-step-c
patches:
- {length: 0.8, friction: 0.5}
- {length: 0.9, friction: 0.5, offset: 0.015}
- {length: 1.3, friction: 0.5, offset: 0.02}
