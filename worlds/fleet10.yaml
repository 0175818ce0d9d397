# Ten robots evenly round a circle of radius 4 m, each bound for the point opposite its start:
# the fleet suite's swap world of ten robots (pronav_bench.suites.swap_world(10, 0), written
# out to 4 decimals). `pronav bench --perf --parts fleet` runs it with one simulator and ten
# controller processes; `ros2 launch pronav_ros sim.launch.py world:=.../worlds/fleet10.yaml`
# starts the same fleet (one controller per robot, namespaced /r1 ... /r10).
robots:
  - {name: r1, x: -2.6947, y: -2.9561, yaw: 0.9597, radius: 0.25, goal: {x: 2.6947, y: 2.9561}}
  - {name: r2, x: -0.5688, y: -3.9594, yaw: 1.3210, radius: 0.25, goal: {x: 0.5688, y: 3.9594}}
  - {name: r3, x: 2.2528, y: -3.3053, yaw: 2.4299, radius: 0.25, goal: {x: -2.2528, y: 3.3053}}
  - {name: r4, x: 3.7333, y: -1.4362, yaw: 2.6336, radius: 0.25, goal: {x: -3.7333, y: 1.4362}}
  - {name: r5, x: 3.8365, y: 1.1320, yaw: -2.9793, radius: 0.25, goal: {x: -3.8365, y: -1.1320}}
  - {name: r6, x: 2.7924, y: 2.8640, yaw: -2.8085, radius: 0.25, goal: {x: -2.7924, y: -2.8640}}
  - {name: r7, x: 0.5603, y: 3.9606, yaw: -1.9605, radius: 0.25, goal: {x: -0.5603, y: -3.9606}}
  - {name: r8, x: -1.9375, y: 3.4995, yaw: -1.1740, radius: 0.25, goal: {x: 1.9375, y: -3.4995}}
  - {name: r9, x: -3.6983, y: 1.5240, yaw: -0.3085, radius: 0.25, goal: {x: 3.6983, y: -1.5240}}
  - {name: r10, x: -3.9014, y: -0.8828, yaw: 0.1968, radius: 0.25, goal: {x: 3.9014, y: 0.8828}}
laser: {beams: 360, fov: 6.283185307179586, range_min: 0.05, range_max: 8.0, rate: 20.0}
limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}
timeout: 60.0
goal_tolerance: 0.25
