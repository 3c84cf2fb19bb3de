# The named feature set 'paper6-terrain' (read by vicdata.features.catalogue).
name: paper6-terrain
version: 2
doc: 'paper6-force plus the running RMS of the normal position error about its own 0.5 Hz mean (high-pass
  at 0.5 Hz, squared, low-pass at 0.5 Hz). On a flat wall the tip rests on a plane and the normal
  error stays put (train-all, teacher: median 0.15 mm) whatever force the policy holds; on rock it
  follows the ground (median 2.0 mm). The force''s statistics cannot tell the two apart once a student
  presses harder than its teacher: its own chatter raises them.'
features:
- {name: pitch_rate, source: angular_velocity, index: 1}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction, source: contact.friction}
- {name: force_normal, source: contact.normal}
- {name: force_normal_slow, source: contact.normal, cutoff_hz: 0.5}
- {name: force_normal_sq_slow, source: contact.normal, power: 2, cutoff_hz: 0.5}
- {name: normal_error_hp_sq_slow, source: position_error, index: 0, highpass_hz: 0.5, power: 2, cutoff_hz: 0.5}
