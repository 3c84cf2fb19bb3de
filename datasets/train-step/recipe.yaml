# regenerate: vicdata generate --recipe train-step
generate:
  surfaces: train-step
  episodes: 60
  seed: 2
  teacher: handcrafted
  pipeline: paper6
  sim:
    randomisation:
      friction_rel: 0.3
