# A laser mounted upside down (roll pi), 0.1 m ahead of the robot centre and 0.15 m up, as on
# small robots whose laser hangs under a plate: beam angle a of its scans looks along -a in
# base_link (the scan is mirrored). A pillar stands left of the straight line to the goal, so
# a controller that reads the scan unmirrored sees it on the right and turns into it.
robot: {x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}
goal: {x: 10.0, y: 0.0}
laser:
  beams: 360
  fov: 6.283185307179586
  range_min: 0.05
  range_max: 10.0
  rate: 20.0
  mount: {x: 0.1, y: 0.0, z: 0.15, roll: 3.141592653589793, pitch: 0.0, yaw: 0.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 60.0
goal_tolerance: 0.25
obstacles:
  - {type: circle, x: 5.0, y: 0.4, radius: 0.8}
