# A moving goal: it starts at (8, -3) and walks north at 0.4 m/s (a person to meet, a cart to
# dock with); the navigator intercepts it. A wall and a post lie between.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 8.0, y: -3.0, velocity: [0.0, 0.4]}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 60.0
goal_tolerance: 0.25
obstacles:
  - {type: polygon, points: [[4.0, -1.5], [4.5, -1.5], [4.5, 1.5], [4.0, 1.5]]}
  - {type: circle, x: 7.0, y: 2.0, radius: 0.5}
