# The named feature set 'paper6' (read by vicdata.features.catalogue).
name: paper6
version: 1
doc: 'The study''s six student inputs: low-pass pitch rate, pitch error, sliding-direction position
  error and velocity, low-pass friction and normal force in the contact frame.'
features:
- {name: pitch_rate_lp, source: angular_velocity, index: 1, cutoff_hz: 5.0}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction_lp, source: contact.friction, cutoff_hz: 5.0}
- {name: force_normal_lp, source: contact.normal, cutoff_hz: 5.0}
