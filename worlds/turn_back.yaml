# The goal lies behind the robot and off its axis: it first turns in place toward it (ALIGNING,
# regulation (35)(ii)), then goes around a box and between two posts. A 270 deg laser, as on a
# real base, leaves the robot blind behind until it has turned.
robot: {x: 0.0, y: 0.0, yaw: 0.3, radius: 0.25}
goal: {x: -7.0, y: 4.0}
laser: {beams: 541, fov: 4.71238898038469, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 1.5, alpha_max: 4.0}
timeout: 60.0
goal_tolerance: 0.25
obstacles:
  - {type: polygon, points: [[-3.4, 0.4], [-2.6, 0.4], [-2.6, 2.6], [-3.4, 2.6]]}
  - {type: circle, x: -5.4, y: 3.0, radius: 0.25}
  - {type: circle, x: -5.0, y: 4.6, radius: 0.3}
  - {type: circle, x: -1.2, y: 2.4, radius: 0.2}
