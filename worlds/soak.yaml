# The soak world (`pronav bench --soak HOURS`): a walled arena of 16 m x 16 m with six still posts
# and four circles that loop through their keyframes for ever (0.4-0.8 m/s), crossing the
# arena's middle; the soak sends the robot a new random goal whenever it reaches one or fails.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 5.0, y: 5.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 100.0
goal_tolerance: 0.25
obstacles:
  - {type: polygon, points: [[-8.2, -8.2], [8.2, -8.2], [8.2, -8.0], [-8.2, -8.0]]}
  - {type: polygon, points: [[-8.2, 8.0], [8.2, 8.0], [8.2, 8.2], [-8.2, 8.2]]}
  - {type: polygon, points: [[-8.2, -8.0], [-8.0, -8.0], [-8.0, 8.0], [-8.2, 8.0]]}
  - {type: polygon, points: [[8.0, -8.0], [8.2, -8.0], [8.2, 8.0], [8.0, 8.0]]}
  - {type: circle, x: 3.0, y: 2.0, radius: 0.4}
  - {type: circle, x: -3.5, y: 3.0, radius: 0.5}
  - {type: circle, x: -2.0, y: -4.0, radius: 0.3}
  - {type: circle, x: 4.5, y: -3.5, radius: 0.45}
  - {type: circle, x: 0.5, y: 5.5, radius: 0.35}
  - {type: circle, x: -5.5, y: -1.0, radius: 0.4}
  - {type: circle, radius: 0.3, keyframes: [[0, -6, -2], [15, 6, -2], [30, -6, -2]], loop: true}
  - {type: circle, radius: 0.3, keyframes: [[0, 2, -6], [20, 2, 6], [40, 2, -6]], loop: true}
  - {type: circle, radius: 0.35, keyframes: [[0, -5, 5], [10, 5, 5], [20, 5, -5], [30, -5, -5], [40, -5, 5]], loop: true}
  - {type: circle, radius: 0.25, keyframes: [[0, 6, 6], [15, -6, 0], [30, 6, 6]], loop: true}
