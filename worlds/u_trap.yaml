# A U-shaped trap opening toward the robot, the goal behind it: the local minimum in which
# potential fields stall. The way round is out of the U's mouth and past an arm.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 11.0, y: 0.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 120.0
goal_tolerance: 0.25
obstacles:
  - {type: polygon, points: [[6.0, -3.0], [6.4, -3.0], [6.4, 3.0], [6.0, 3.0]]}
  - {type: polygon, points: [[3.0, 2.6], [6.0, 2.6], [6.0, 3.0], [3.0, 3.0]]}
  - {type: polygon, points: [[3.0, -3.0], [6.0, -3.0], [6.0, -2.6], [3.0, -2.6]]}
