# regenerate: vicdata generate --recipe train-all
# every training family in one dataset: episode e runs surface e mod 19 of
# train-flat (8 walls) + train-step (3) + train-rock (8)
generate:
  surfaces: train-flat+train-step+train-rock
  episodes: 152
  seed: 4
  teacher: handcrafted
  pipeline: paper6
  sim:
    randomisation:
      friction_rel: 0.3
