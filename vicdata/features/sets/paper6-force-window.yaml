# The named feature set 'paper6-force-window' (read by vicdata.features.catalogue).
name: paper6-force-window
version: 1
doc: 'paper6-force with its own last second: the eight features now and 0.1, 0.2, ..., 1.0 s ago (88
  inputs, tap-major). The friction under the tip and the wall''s unevenness show in how the forces
  and errors moved over the last second, not in one instant; the network''s first layer over the window
  is a 1-D convolution whose kernel spans it.'
features:
- {name: pitch_rate, source: angular_velocity, index: 1}
- {name: pitch_error, source: attitude_error, index: 1}
- {name: position_error_slide, source: position_error, index: 2}
- {name: velocity_slide, source: linear_velocity, index: 2}
- {name: force_friction, source: contact.friction}
- {name: force_normal, source: contact.normal}
- {name: force_normal_slow, source: contact.normal, cutoff_hz: 0.5}
- {name: force_normal_sq_slow, source: contact.normal, power: 2, cutoff_hz: 0.5}
history: {window_s: 1.0, spacing_s: 0.1}
