# Two robots whose straight paths cross: each sees the other as an obstacle in its scan.
# The simulator node serves them under the namespaces /r1 and /r2.
robots:
  - {name: r1, x: 0.0, y: -3.0, yaw: 0.5404195, radius: 0.25, goal: {x: 10.0, y: 3.0}}
  - {name: r2, x: 0.0, y: 3.0, yaw: -0.5404195, radius: 0.25, goal: {x: 10.0, y: -3.0}}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 60.0
goal_tolerance: 0.25
obstacles:
  - {type: circle, x: 5.0, y: 0.0, radius: 0.5}
