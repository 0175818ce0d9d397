# Odometry that drifts and a localization that corrects it, as AMCL does on a robot: the
# reported speed is 5 % high and the heading drifts 0.005 rad per metre, so without
# correction the odometry is about 0.5 m off at the goal; the simulator publishes map -> odom
# (the truth composed with the inverse of the odometry) at 2 Hz, 0.1 s late. The goal is in
# map: a controller that transforms it through TF arrives in the true world.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 12.0, y: 3.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
dynamics:
  odometry_drift: {v: 0.05, w: 0.0, yaw_per_metre: 0.005}
localization: {rate: 2.0, delay: 0.1}
timeout: 60.0
goal_tolerance: 0.25
obstacles:
  - {type: circle, x: 5.0, y: 1.2, radius: 0.6}
  - {type: circle, x: 9.0, y: 3.2, radius: 0.5}
