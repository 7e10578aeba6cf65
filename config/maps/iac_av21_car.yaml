# The Dallara AV-21 of the IAC log for the estimator (tire_force_calibrate, tire_force_estimate):
# mass and CG from the source's configuration (790 kg, CG 1.248 m behind the front axle,
# 1.7328 m ahead of the rear one); tracks, CG height and tyre radius are the IL-15 chassis'
# approximate values (SOURCES.md), the yaw inertia the source's assumed value. Rear-wheel
# drive: the front wheels roll freely. The log has no lateral acceleration: the lateral
# specific force is the odometry's r vx (+ vy' in the observed forces).
tire_slip_estimator:
  ros__parameters:
    lateral_acceleration_source: odom
    vehicle:
      mass: 790.0
      yaw_inertia: 1000.0
      wheelbase: 2.9808
      cg_to_front_axle: 1.248
      cg_height: 0.3
      track_front: 1.6
      track_rear: 1.6
    front_left: {radius: 0.3}
    front_right: {radius: 0.3}
    rear_left: {radius: 0.3}
    rear_right: {radius: 0.3}
