# Paper Fig. 11 (Section 7.3): a large obstacle on the line of sight. Goal (0, 0), start (10, 0)
# facing the goal, rectangle [4, 7] x [-2, 2]. PN with N = 3.25, a = +-35 deg detours around it;
# potential fields stall in front of it (Fig. 10).
robot: {x: 10.0, y: 0.0, yaw: 3.1415927, radius: 0.25}
goal: {x: 0.0, y: 0.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 100.0
goal_tolerance: 0.25
obstacles:
  - {type: polygon, points: [[4.0, -2.0], [7.0, -2.0], [7.0, 2.0], [4.0, 2.0]]}
