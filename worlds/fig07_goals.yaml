# Paper Fig. 7 (Section 7.1): the same start and law (N = 3, a = 0) reach goals at different
# places. Start at the origin with theta0 = 132.57 deg; the paper's goals are (25, 25), (30, 30)
# and (35, 35): this world holds (30, 30); run the others with a goal override
# (sim_node.episode.run_episode(..., goal=Goal(25, 25))). Units are the paper's, read as metres.
robot: {x: 0.0, y: 0.0, yaw: 2.3137830, radius: 0.25}
goal: {x: 30.0, y: 30.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 200.0
goal_tolerance: 0.25
obstacles: []
