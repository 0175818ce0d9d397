# Paper Figs. 8 and 9 (Section 7.2), right detour: goal (20, 20), start (20, 0), N = 3,
# a = +pi/3. The start heading meets the law's initial condition theta0 = 3 pi/2 + pi/3
# = 330 deg; the path ends with the LOS angle (2 pi - a) / M = 150 deg (Fig. 9).
robot: {x: 20.0, y: 0.0, yaw: -0.5235988, radius: 0.25}
goal: {x: 20.0, y: 20.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 150.0
goal_tolerance: 0.25
obstacles: []
