# The TurtleBot3 Waffle Pi in the simulator: the robot of config/robots/turtlebot3_waffle_pi.yaml
# (disc, limits, laser; a test checks that they agree), in a small room with a few boxes.
#   ros2 launch pronav_ros sim.launch.py robot:=turtlebot3_waffle_pi
robot: {name: robot, x: 0.0, y: 0.0, yaw: 0.0, radius: 0.22}  # costmap robot_radius (Nav2 params)
goal: {x: 6.0, y: 0.0}
laser:  # LDS-01: 360 beams at 5 Hz, 0.12-3.5 m; +-15 mm to 0.5 m, +-5 % beyond (noise: estimate)
  beams: 360
  fov: 6.283185307179586
  range_min: 0.12
  range_max: 3.5
  rate: 5.0
  noise_std: 0.015
limits: {v_max: 0.26, w_max: 1.82, a_max: 2.5, alpha_max: 3.2}  # e-manual; Nav2 params
dynamics: {command_latency: 0.1}  # estimate: 0.1 s from cmd_vel to the wheels
goal_tolerance: 0.25
timeout: 90.0
obstacles:
  - {type: circle, x: 2.0, y: 0.1, radius: 0.3}
  - {type: circle, x: 3.8, y: -0.6, radius: 0.25}
  - {type: polygon, points: [[4.2, 0.2], [4.7, 0.2], [4.7, 1.2], [4.2, 1.2]]}
