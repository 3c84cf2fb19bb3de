# The named feature set 'paper6-force-lowpass' (read by vicdata.features.catalogue).
name: paper6-force-lowpass
version: 2
doc: paper6-force with paper6's 5 Hz low-pass on its six signals (the filtering ablation's twin; the
  slow statistics are the same).
features:
- {name: pitch_rate_lp, source: angular_velocity, index: 1, cutoff_hz: 5.0}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction_lp, source: contact.friction, cutoff_hz: 5.0}
- {name: force_normal_lp, source: contact.normal, cutoff_hz: 5.0}
- {name: force_normal_slow, source: contact.normal, cutoff_hz: 0.5}
- {name: force_normal_sq_slow, source: contact.normal, power: 2, cutoff_hz: 0.5}
