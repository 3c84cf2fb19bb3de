# The named feature set 'rich' (read by vicdata.features.catalogue).
name: rich
version: 1
doc: paper6 plus normal position error, pitch, low-pass body accelerations along the normal and sliding
  axes, low-pass pitch moment at the sensor, applied gains.
features:
- {name: pitch_rate_lp, source: angular_velocity, index: 1, cutoff_hz: 5.0}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction_lp, source: contact.friction, cutoff_hz: 5.0}
- {name: force_normal_lp, source: contact.normal, cutoff_hz: 5.0}
- {name: normal_error, source: position_error, index: 0}
- {name: pitch, source: attitude_rpy, index: 1}
- {name: accel_normal_lp, source: imu_accel, index: 0, cutoff_hz: 5.0}
- {name: accel_slide_lp, source: imu_accel, index: 2, cutoff_hz: 5.0}
- {name: moment_pitch_lp, source: contact.moment, index: 1, cutoff_hz: 5.0}
- {name: gain_k_l, source: gains, index: 0}
- {name: gain_k_a, source: gains, index: 1}
