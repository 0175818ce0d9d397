# The Jackal in the simulator: the robot of config/robots/jackal.yaml (disc, limits, laser; a
# test checks that they agree), among a few boxes.
#   ros2 launch pronav_ros sim.launch.py robot:=jackal
robot: {name: robot, x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}  # BARN's Jackal disc
goal: {x: 12.0, y: 0.0}
laser:  # Hokuyo UST-10LX: 270 deg, 1081 beams, 40 Hz, 0.06-10 m, +-40 mm
  beams: 1081
  fov: 4.71238898038469
  range_min: 0.06
  range_max: 10.0
  rate: 40.0
  noise_std: 0.02
limits: {v_max: 2.0, w_max: 4.0, a_max: 2.0, alpha_max: 6.0}  # spec sheet, jackal_control; estimate
dynamics: {command_latency: 0.1}  # estimate: 0.1 s from cmd_vel to the wheels
goal_tolerance: 0.25
timeout: 60.0
obstacles:
  - {type: circle, x: 3.0, y: 0.1, radius: 0.4}
  - {type: circle, x: 6.0, y: -0.8, radius: 0.3}
  - {type: polygon, points: [[8.0, 0.3], [8.8, 0.3], [8.8, 1.8], [8.0, 1.8]]}
