# regenerate: vicdata generate --recipe train-flat
generate:
  surfaces: train-flat
  episodes: 160
  seed: 1
  teacher: handcrafted
  pipeline: paper6
  sim:
    randomisation:
      friction_rel: 0.3
