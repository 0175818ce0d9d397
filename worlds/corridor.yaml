# A corridor 3 m wide and 24 m long with staggered posts: the goal is straight ahead, the way
# needs small deviations without touching the walls.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 22.0, y: 0.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 100.0
goal_tolerance: 0.25
obstacles:
  - {type: polygon, points: [[-2.0, 1.5], [24.0, 1.5], [24.0, 1.8], [-2.0, 1.8]]}
  - {type: polygon, points: [[-2.0, -1.8], [24.0, -1.8], [24.0, -1.5], [-2.0, -1.5]]}
  - {type: polygon, points: [[-2.0, -1.5], [-1.7, -1.5], [-1.7, 1.5], [-2.0, 1.5]]}
  - {type: circle, x: 6.0, y: 0.6, radius: 0.3}
  - {type: circle, x: 11.0, y: -0.6, radius: 0.3}
  - {type: circle, x: 16.0, y: 0.5, radius: 0.35}
