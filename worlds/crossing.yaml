# A person crossing the robot's path: a circle of radius 0.3 m walks across the line from start
# to goal at 0.8 m/s, timed to be there when the robot is (a collision course for a robot that
# ignores it); a second one walks the other way a little later. Two posts stand still.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 12.0, y: 0.0}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 60.0
goal_tolerance: 0.25
obstacles:
  - {type: circle, radius: 0.3, keyframes: [[0.0, 5.0, -4.0], [10.0, 5.0, 4.0]], loop: false}
  - {type: circle, radius: 0.3, keyframes: [[2.0, 8.5, 4.5], [13.0, 8.5, -4.3]], loop: false}
  - {type: circle, x: 3.0, y: 1.5, radius: 0.3}
  - {type: circle, x: 10.0, y: -1.2, radius: 0.4}
