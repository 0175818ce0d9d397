# A forest of 45 posts (radius 0.2-0.5 m, gaps at least 0.8 m) between start and goal,
# generated once with numpy seed 7; the goal lies 20 m ahead.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 20.0, y: 0.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 100.0
goal_tolerance: 0.25
obstacles:
  - {type: circle, x: 12.0, y: 4.77, radius: 0.43}
  - {type: circle, x: 5.6, y: -2.4, radius: 0.46}
  - {type: circle, x: 2.08, y: 3.85, radius: 0.44}
  - {type: circle, x: 9.49, y: -2.36, radius: 0.28}
  - {type: circle, x: 6.08, y: -0.66, radius: 0.35}
  - {type: circle, x: 4.56, y: 1.35, radius: 0.21}
  - {type: circle, x: 2.57, y: 0.18, radius: 0.34}
  - {type: circle, x: 16.67, y: 1.55, radius: 0.35}
  - {type: circle, x: 7.91, y: -5.96, radius: 0.45}
  - {type: circle, x: 10.16, y: 4.17, radius: 0.39}
  - {type: circle, x: 13.87, y: -4.9, radius: 0.36}
  - {type: circle, x: 11.57, y: -5.29, radius: 0.32}
  - {type: circle, x: 7.17, y: -4.2, radius: 0.44}
  - {type: circle, x: 8.07, y: 5.74, radius: 0.38}
  - {type: circle, x: 11.68, y: 1.66, radius: 0.4}
  - {type: circle, x: 4.41, y: -0.72, radius: 0.27}
  - {type: circle, x: 15.52, y: 5.34, radius: 0.47}
  - {type: circle, x: 8.02, y: -1.07, radius: 0.27}
  - {type: circle, x: 2.4, y: -1.53, radius: 0.21}
  - {type: circle, x: 3.97, y: 5.61, radius: 0.4}
  - {type: circle, x: 8.85, y: 0.28, radius: 0.46}
  - {type: circle, x: 16.55, y: -4.19, radius: 0.48}
  - {type: circle, x: 10.21, y: 2.71, radius: 0.27}
  - {type: circle, x: 11.29, y: -0.88, radius: 0.46}
  - {type: circle, x: 6.02, y: 3.67, radius: 0.4}
  - {type: circle, x: 13.47, y: 1.56, radius: 0.49}
  - {type: circle, x: 2.81, y: -3.45, radius: 0.47}
  - {type: circle, x: 15.04, y: 2.76, radius: 0.23}
  - {type: circle, x: 16.61, y: 3.62, radius: 0.46}
  - {type: circle, x: 2.48, y: -5.76, radius: 0.28}
  - {type: circle, x: 4.58, y: -5.68, radius: 0.4}
  - {type: circle, x: 9.32, y: -5.02, radius: 0.43}
  - {type: circle, x: 11.26, y: -2.4, radius: 0.22}
  - {type: circle, x: 11.92, y: -3.75, radius: 0.33}
  - {type: circle, x: 16.14, y: -1.5, radius: 0.41}
  - {type: circle, x: 3.55, y: 2.73, radius: 0.43}
  - {type: circle, x: 13.97, y: 4.76, radius: 0.24}
  - {type: circle, x: 15.51, y: 0.51, radius: 0.32}
  - {type: circle, x: 13.52, y: -0.54, radius: 0.22}
  - {type: circle, x: 8.33, y: 3.49, radius: 0.46}
  - {type: circle, x: 17.67, y: 5.3, radius: 0.27}
  - {type: circle, x: 7.05, y: 1.2, radius: 0.22}
  - {type: circle, x: 13.77, y: -2.38, radius: 0.25}
  - {type: circle, x: 17.98, y: -1.77, radius: 0.33}
  - {type: circle, x: 13.3, y: 3.25, radius: 0.22}
