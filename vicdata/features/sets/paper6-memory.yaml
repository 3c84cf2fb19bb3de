# The named feature set 'paper6-memory' (read by vicdata.features.catalogue).
name: paper6-memory
version: 1
doc: 'paper6-towers plus the same running variance of the normal position error with a slow memory
  (its low-pass at 0.1 Hz, ~1.6 s, instead of 0.5 Hz). Rock is a mosaic of tilted flat patches: within
  a patch the 0.5 Hz variance falls to a flat wall''s within a second, and a k_l that reads only it
  eases off on rock between transitions; the slow one stays decades above a flat wall''s across a
  rock wall (and for a few seconds after a step). For a k_l tower over MEMORY_K_L (no friction ratio:
  the teacher''s k_l does not depend on friction).'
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
k_l_inputs: [position_error_slide, velocity_slide, normal_error_var_log, normal_error_var_slow_log]
