# eval-3patch: the study's evaluation wall, low / high / low friction.
name: eval-3patch
patches:
- {length: 0.8, friction: 0.12}
- {length: 0.9, friction: 0.58}
- {length: 1.3, friction: 0.12}
