# regenerate: vicdata generate --recipe train-all-noisy
# train-all with the flight-like sensor noise on during training (the study's noisy-training
# ablation): white F/T and IMU noise, 87 Hz rotor vibration, F/T bias drift (vicdata synth-flights)
generate:
  surfaces: train-flat+train-step+train-rock
  episodes: 152
  seed: 4
  teacher: handcrafted
  pipeline: paper6
  sim:
    randomisation:
      friction_rel: 0.3
    task:
      ft_noise: [0.05, 0.004]
      imu_noise: [0.05, 0.004]
      ft_vibration: 0.15
      imu_vibration: 0.6
      ft_bias_walk: 0.03
