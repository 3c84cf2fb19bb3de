# regenerate: vicdata generate --recipe demo-flat
generate:
  surfaces: train-flat
  episodes: 12
  seed: 0
  teacher: handcrafted
  pipeline: paper6
