# The TurtleBot3 Burger in the simulator: the robot of config/robots/turtlebot3_burger.yaml
# (disc, limits, laser; a test checks that they agree), in a small room with a few boxes.
#   ros2 launch pronav_ros sim.launch.py robot:=turtlebot3_burger
# The bench's robots suite (pronav_bench/suites.py) puts this robot in its own fields.
robot: {name: robot, x: 0.0, y: 0.0, yaw: 0.0, radius: 0.105}  # costmap robot_radius (Nav2 params)
goal: {x: 4.0, y: 0.0}
laser:  # LDS-01: 360 beams at 5 Hz, 0.12-3.5 m; +-15 mm to 0.5 m, +-5 % beyond (noise: estimate)
  beams: 360
  fov: 6.283185307179586
  range_min: 0.12
  range_max: 3.5
  rate: 5.0
  noise_std: 0.015
limits: {v_max: 0.22, w_max: 2.84, a_max: 2.5, alpha_max: 3.2}  # e-manual; Nav2 params
dynamics: {command_latency: 0.1}  # estimate: 0.1 s from cmd_vel to the wheels
goal_tolerance: 0.25
timeout: 90.0
obstacles:
  - {type: circle, x: 1.5, y: 0.05, radius: 0.15}
  - {type: circle, x: 2.6, y: -0.4, radius: 0.12}
  - {type: polygon, points: [[2.9, 0.1], [3.2, 0.1], [3.2, 0.6], [2.9, 0.6]]}
