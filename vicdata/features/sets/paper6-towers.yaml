# The named feature set 'paper6-towers' (read by vicdata.features.catalogue).
name: paper6-towers
version: 1
doc: 'paper6-force plus two inputs that do not scale with the normal stiffness: the friction ratio
  F_par / F_perp (the friction coefficient while sliding, 0 while not pressing) and the log of the
  running variance of the normal position error about its 0.5 Hz mean (the terrain under the tip:
  flat walls and rock lie decades apart, at any force). For a student whose k_l reads only the gain-invariant
  inputs (train-bc --k-l-inputs position_error_slide,velocity_slide,friction_ratio,normal_error_var_log):
  every force, and the pitch error the friction torque makes, grows with the k_l that causes it, and
  a k_l that reads them runs away on high-friction flat walls.'
features:
- {name: pitch_rate, source: angular_velocity, index: 1}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction, source: contact.friction}
- {name: force_normal, source: contact.normal}
- {name: force_normal_slow, source: contact.normal, cutoff_hz: 0.5}
- {name: force_normal_sq_slow, source: contact.normal, power: 2, cutoff_hz: 0.5}
- {name: friction_ratio, source: contact.ratio}
- {name: normal_error_var_log, source: position_error, index: 0, highpass_hz: 0.5, power: 2, cutoff_hz: 0.5, log_floor: 1.0e-10}
k_l_inputs: [position_error_slide, velocity_slide, friction_ratio, normal_error_var_log]
