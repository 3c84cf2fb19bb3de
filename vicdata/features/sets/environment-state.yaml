# The named feature set 'environment-state' (read by vicdata.features.catalogue).
name: environment-state
version: 1
doc: 'LeRobot''s observation.environment_state: what the vehicle feels of the wall and of its own
  motion, deployable signals only, unfiltered: the F/T wrench in the contact frame (the wall''s force
  on the tool along the normal, the friction direction and laterally [N]; its moment about the sensor
  [N m]) and the IMU (specific force [m/s^2], rate [rad/s], body frame).'
features:
- {name: force_normal, source: contact.normal}
- {name: force_friction, source: contact.friction}
- {name: force_lateral, source: contact.lateral}
- {name: moment_x, source: contact.moment, index: 0}
- {name: moment_y, source: contact.moment, index: 1}
- {name: moment_z, source: contact.moment, index: 2}
- {name: imu_accel_x, source: imu_accel, index: 0}
- {name: imu_accel_y, source: imu_accel, index: 1}
- {name: imu_accel_z, source: imu_accel, index: 2}
- {name: imu_gyro_x, source: imu_gyro, index: 0}
- {name: imu_gyro_y, source: imu_gyro, index: 1}
- {name: imu_gyro_z, source: imu_gyro, index: 2}
