# regenerate: vicdata generate --recipe sim-eval-3patch
# the sim counterpart of the synthetic flight logs in datasets/flights-synthetic (same wall,
# same teacher, same 10 s episodes) for `vicdata compare`
generate:
  surfaces: eval-3patch
  episodes: 4
  seed: 0
  teacher: handcrafted
  pipeline: paper6
  sim:
    task:
      duration_s: 10.0
