# The named feature set 'paper6-nolowpass' (read by vicdata.features.catalogue).
name: paper6-nolowpass
version: 2
doc: 'paper6 with every low-pass removed (cutoff 0): the filtering ablation.'
features:
- {name: pitch_rate, source: angular_velocity, index: 1}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction, source: contact.friction}
- {name: force_normal, source: contact.normal}
