# The named feature set 'paper6-rough' (read by vicdata.features.catalogue).
name: paper6-rough
version: 2
doc: 'paper6 unfiltered (the shipped student''s inputs) plus three slow statistics that tell a flat
  wall from uneven ground: the normal force, its square and the squared pitch rate, each through a
  0.5 Hz low-pass (their mean over the last ~0.3 s; the normal force''s variance is the second minus
  the first squared). On a flat wall the teacher''s k_l while sliding is predictable; on steps and
  rock it stiffens before ground that no input shows, and a student that cannot tell the two apart
  leans the same way on both.'
features:
- {name: pitch_rate, source: angular_velocity, index: 1}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction, source: contact.friction}
- {name: force_normal, source: contact.normal}
- {name: force_normal_slow, source: contact.normal, cutoff_hz: 0.5}
- {name: force_normal_sq_slow, source: contact.normal, power: 2, cutoff_hz: 0.5}
- {name: pitch_rate_sq_slow, source: angular_velocity, index: 1, power: 2, cutoff_hz: 0.5}
