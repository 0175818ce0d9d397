# Paper Fig. 14 (Section 7.5): online deviation among several obstacles, start at the origin,
# goal (100, 100). The paper gives no obstacle coordinates; these are placed as in its figure,
# on and near the diagonal, so that the robot needs intermediary goals (the paper's G1..G4,
# phases (N, a) = (3, 0), (1.5, -1.6), (2, -1.17), (5, 0), (5, 0)).
robot: {x: 0.0, y: 0.0, yaw: 0.7853982, radius: 0.25}
goal: {x: 100.0, y: 100.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 400.0
goal_tolerance: 0.25
obstacles:
  - {type: circle, x: 20.0, y: 21.0, radius: 5.0}
  - {type: circle, x: 38.0, y: 44.0, radius: 6.0}
  - {type: polygon, points: [[50.0, 46.0], [62.0, 50.0], [58.0, 60.0], [48.0, 56.0]]}
  - {type: circle, x: 72.0, y: 70.0, radius: 5.0}
  - {type: circle, x: 66.0, y: 82.0, radius: 3.0}
  - {type: circle, x: 88.0, y: 90.0, radius: 4.0}
