# Parameters of the simulator node (node name pronav_simulator), with their defaults.
#   ros2 run pronav_ros simulator --ros-args --params-file config/simulator.yaml
# (in the venv: .venv/bin/simulator [WORLD_FILE] --ros-args --params-file config/simulator.yaml)
# Every value is range-checked at start-up (a bad value stops the node with the reason);
# real_time_factor, lockstep_timeout and cmd_timeout can also be changed at run time.
# This file, the node's table (pronav_ros/simulator_node.py) and the README table agree: a test checks it.
pronav_simulator:
  ros__parameters:
    # World YAML file (sim_node.world schema); empty: the shipped worlds/demo.yaml (start-up only).
    world_file: ""
    # Engine steps per second of sim time; odometry is published at every step. Range: [1, 1000]
    # (start-up only).
    step_rate: 20.0
    # Sim seconds per wall second; 0 is lockstep (step as soon as every robot answered the last
    # odometry). Range: [0, 1000].
    real_time_factor: 1.0
    # Lockstep: wall seconds to wait for the cmd_vel answering the last odometry before stepping
    # with the last commands. Range: [0.001, 60].
    lockstep_timeout: 1.0
    # Sim seconds without cmd_vel after which a robot is commanded to stop; 0 never stops it. Range:
    # [0, 3600].
    cmd_timeout: 0.5
    # Publish /clock and stamp messages with sim time; false stamps them with the wall clock (for
    # real_time_factor 1) (start-up only).
    publish_clock: true
    # Frame of odometry poses (and of obstacle markers without a localization) (start-up only).
    odom_frame: "odom"
    # Child frame of the odometry and of odom_frame -> base_frame on /tf (the robot) (start-up
    # only).
    base_frame: "base_link"
    # Frame of the scans; another than base_frame gets the world's laser mount as base_frame ->
    # laser_frame on /tf_static (a mount off the robot centre needs one) (start-up only).
    laser_frame: "base_link"
    # World frame in a world with a localization block: map_frame -> odom_frame on /tf, obstacle
    # markers and initial poses in it (start-up only).
    map_frame: "map"
    # Subscribe cmd_vel as TwistStamped instead of Twist (start-up only).
    use_stamped_cmd_vel: false
    # Auto: topics under /<robot name>/ when the world has several robots; always: also for a single
    # robot. One of: auto, always (start-up only).
    robot_namespaces: "auto"
    # Seed of the laser and odometry noise. Range: [0, 2147483647] (start-up only).
    seed: 0
