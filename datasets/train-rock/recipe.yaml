# regenerate: vicdata generate --recipe train-rock
generate:
  surfaces: train-rock
  episodes: 160
  seed: 3
  teacher: handcrafted
  pipeline: paper6
  sim:
    randomisation:
      friction_rel: 0.3
