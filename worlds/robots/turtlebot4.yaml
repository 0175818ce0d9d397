# The TurtleBot 4 in the simulator: the robot of config/robots/turtlebot4.yaml (disc, limits,
# laser; a test checks that they agree), in a small room with a few boxes.
#   ros2 launch pronav_ros sim.launch.py robot:=turtlebot4
robot: {name: robot, x: 0.0, y: 0.0, yaw: 0.0, radius: 0.175}  # costmap robot_radius (Nav2 params)
goal: {x: 6.0, y: 0.0}
laser:  # RPLIDAR A1M8: 360 deg at 5.5 Hz, 0.15-12 m, 720 beams (estimate); noise: estimate
  beams: 720
  fov: 6.283185307179586
  range_min: 0.15
  range_max: 12.0
  rate: 5.5
  noise_std: 0.01
limits: {v_max: 0.31, w_max: 1.9, a_max: 1.0, alpha_max: 3.2}  # user manual; estimate; Nav2
dynamics: {command_latency: 0.1}  # estimate: 0.1 s from cmd_vel to the wheels
goal_tolerance: 0.25
timeout: 90.0
obstacles:
  - {type: circle, x: 2.0, y: 0.1, radius: 0.3}
  - {type: circle, x: 3.8, y: -0.6, radius: 0.25}
  - {type: polygon, points: [[4.2, 0.2], [4.7, 0.2], [4.7, 1.2], [4.2, 1.2]]}
