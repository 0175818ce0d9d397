# The world of `make demo`: a wall across the line of sight and two posts behind it, so the
# robot has to leave the straight line, pass the wall and thread past the posts (about 20-40 s).
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 18.0, y: 0.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 90.0
goal_tolerance: 0.25
obstacles:
  - {type: polygon, points: [[6.0, -2.5], [7.0, -2.5], [7.0, 2.5], [6.0, 2.5]]}
  - {type: circle, x: 12.0, y: 2.6, radius: 1.0}
  - {type: circle, x: 12.5, y: -1.6, radius: 0.8}
