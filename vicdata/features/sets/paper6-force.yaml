# The named feature set 'paper6-force' (read by vicdata.features.catalogue).
name: paper6-force
version: 2
doc: 'paper6 unfiltered plus the two slow statistics of the normal force (its 0.5 Hz low-pass and
  that of its square: mean and variance over the last ~0.3 s) that tell a flat wall from uneven ground;
  paper6-rough without the squared pitch rate, which grows with friction on a flat wall as it does
  on rock (the shipped student''s inputs).'
features:
- {name: pitch_rate, source: angular_velocity, index: 1}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction, source: contact.friction}
- {name: force_normal, source: contact.normal}
- {name: force_normal_slow, source: contact.normal, cutoff_hz: 0.5}
- {name: force_normal_sq_slow, source: contact.normal, power: 2, cutoff_hz: 0.5}
