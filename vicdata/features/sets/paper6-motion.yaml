# The named feature set 'paper6-motion' (read by vicdata.features.catalogue).
name: paper6-motion
version: 1
doc: 'paper6-memory plus two signals of the tip''s motion normal to the wall that react within a control
  period or two and let go of a step sooner: the running variance of the normal position error through
  a 5 Hz low-pass (its log; in the first periods after a step it reads ~7x the 0.5 Hz one, which then
  holds the step for seconds) and the vehicle''s velocity along the wall normal (world x; ~0 on a
  flat wall and between steps, a few cm/s on rock, towards the wall when the wall falls away under
  it). Neither grows with the normal stiffness in steady contact. For a k_l tower over MOTION_K_L:
  a k_l that reads no force could not see the tool leave a wall that steps down.'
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
- {name: normal_error_var_slow_log, source: position_error, index: 0, highpass_hz: 0.5, power: 2, cutoff_hz: 0.1, log_floor: 1.0e-10}
- {name: normal_error_var_fast_log, source: position_error, index: 0, highpass_hz: 0.5, power: 2, cutoff_hz: 5.0, log_floor: 1.0e-10}
- {name: velocity_normal, source: linear_velocity, index: 0}
k_l_inputs: [position_error_slide, velocity_slide, normal_error_var_log, normal_error_var_slow_log,
  normal_error_var_fast_log, velocity_normal]
