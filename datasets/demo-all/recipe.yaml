# regenerate: vicdata generate --recipe demo-all
# the demo's dataset: two cycles of the 19 training walls (flat, steps, rock)
generate:
  surfaces: train-flat+train-step+train-rock
  episodes: 38
  seed: 0
  teacher: handcrafted
  pipeline: paper6
  sim:
    randomisation:
      friction_rel: 0.3
