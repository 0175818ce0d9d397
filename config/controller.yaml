# Parameters of the controller node (pronav_controller), with their defaults.
#   ros2 run pronav_ros controller --ros-args --params-file config/controller.yaml
# Every value is range-checked at start-up (a bad value stops the node with the reason) and
# at run time (ros2 param set refuses it with the reason). Units are SI: m, rad, s.
# Written by `python -m pronav_ros.controller_docs` from the node's parameter table
# (pronav_ros/controller_params.py); a test checks that they agree.
pronav_controller:
  ros__parameters:

    # --- navigator (pronav_core.navigation.navigator) ---
    # Navigation constant N of the law theta = N sigma + a (19); 1 is pursuit. Range: [1, 20].
    navigation_constant: 3.0
    # Deviation angle a of the law (19) in rad, from the LOS at the law's start (los_reference
    # start) or the paper's absolute one (los_reference odom). Range: [-3.14159, 3.14159].
    deviation_angle: 0.0
    # Direction sigma is measured from: 'start' = the LOS when the law starts (rotation invariant),
    # 'odom' = the odometry x axis as in the paper. Range: one of start, odom.
    los_reference: "start"
    # Cruise linear speed v (m/s). Range: [0.01, 10].
    linear_speed: 0.5
    # Lowest speed while approaching the goal (m/s), so that it is reached. Range: [0, 1].
    min_linear_speed: 0.05
    # Limit of |w| (rad/s). Range: [0.05, 20].
    max_angular_speed: 1.5
    # Limit of |dv/dt| (m/s^2); also the braking used to slow for the goal and obstacles. Range:
    # [0.01, 50].
    max_linear_accel: 1.0
    # Limit of |dw/dt| (rad/s^2). Range: [0.01, 100].
    max_angular_accel: 3.0
    # Gain k_theta (1/s) of the feedback that holds theta = N sigma + a; 0 = the paper's w = N
    # sigma' alone. Range: [0, 20].
    heading_gain: 2.0
    # Heading error (rad) from theta = N sigma + a above which the robot first turns in place
    # (ALIGNING, regulation (35)(ii)) until below half of it. Range: [0.01, 1.5708].
    heading_tolerance: 0.35
    # Distance (m) to the goal at which it is REACHED. Range: [0.01, 10].
    goal_tolerance: 0.25
    # Heading error (rad) from a goal's orientation within which it is REACHED; pi or more (the
    # default pi) = position only, any heading will do (Nav2's yaw_goal_tolerance is 0.25). Range:
    # [0.01, 6.28319].
    goal_yaw_tolerance: 3.141592653589793
    # A goal displaced by more than this (m) between two observations is a new goal (preemption);
    # less is the same goal moving (interception). Range: [0, 100].
    goal_jump_distance: 1.0
    # Radius (m) of the disc enclosing the robot. Range: [0, 5].
    robot_radius: 0.2
    # Clearance (m) added to robot_radius when obstacles are inflated (Section 6.1). Range: [0, 2].
    safety_margin: 0.1
    # Distance r0 (m) within which an obstacle on the collision course triggers avoidance (Section
    # 6.3); in family mode the length of the predicted paths judged against the scan. Range: [0.1,
    # 50].
    active_region: 3.0
    # 'paper' = Section 6.3 as written, 'family' = choose among predicted closed-form paths (42).
    # Range: one of family, paper.
    avoidance_mode: "family"
    # Time (s) without getting progress_distance closer to the goal before FAILED. Range: [0.1,
    # 3600].
    progress_timeout: 30.0
    # Range decrease (m) that counts as progress toward the goal. Range: [0, 10].
    progress_distance: 0.2
    # Scan points farther apart than this (m) belong to different obstacles. Range: [0.01, 5].
    cluster_gap: 0.3
    # Largest extent (m) of one obstacle cluster; longer walls are split so that their enclosing
    # circles stay tight. Range: [0.02, 10].
    cluster_size: 0.15
    # Paths (42) predicted per step in family mode (bounded cost). Range: [4, 256].
    family_candidates: 36
    # Points per predicted path (42): each family candidate and the published plan. Range: [4, 200].
    path_samples: 16
    # Follow the scan's round objects from scan to scan (Kalman tracks) and avoid the moving ones
    # where they will be; false: every scan is a still picture.
    moving_obstacles: true
    # Time (s) ahead over which moving obstacles are predicted along the paths and the stop checked.
    # Range: [0.2, 20].
    prediction_horizon: 3.0
    # Time (s) from sending a command to the base acting on it: the pose is moved forward by it
    # along the current arc before the command is chosen. Range: [0, 2].
    command_latency: 0.0

    # --- node: timing, inputs, frames ---
    # Control steps per second (Hz, node clock); 0 = one step on every odometry message (use 0 with
    # the simulator in lockstep, real_time_factor 0). Range: [0, 1000].
    control_frequency: 20.0
    # Odometry older than this (s, node clock: sim time with use_sim_time) stops the robot: state
    # STALE until odometry returns. Range: [0.01, 60].
    odom_timeout: 0.5
    # A scan older than this (s, node clock: sim time with use_sim_time) stops the robot: state
    # STALE until scans return. Range: [0.01, 60].
    scan_timeout: 0.5
    # Steady seconds the node clock may stand still since the last odometry (fall behind the steady
    # clock: a stopped /clock, a dead simulator) before the robot is stopped (STALE); keep it above
    # the lockstep simulator's lockstep_timeout, which holds the sim clock until the slowest robot
    # answered. Range: [0.01, 60].
    clock_timeout: 2.0
    # Longest lag or lead (s) of a scan's header stamp from the latest odometry's that is bridged by
    # placing the scan where the robot was then (along the odometry's arc, back or forward); a
    # longer one is taken for clocks out of step: the scan is placed at the latest pose, logged.
    # Range: [0, 5].
    scan_lag_limit: 0.3
    # Publish cmd_vel as geometry_msgs/TwistStamped instead of Twist (Nav2's
    # enable_stamped_cmd_vel). Range: read-only (start-up only).
    use_stamped_cmd_vel: false
    # Frame of the odometry pose, in which the robot is steered; odometry in any other frame is
    # refused, goals in another frame are transformed into it through TF. Range: read-only (start-up
    # only).
    odom_frame: "odom"
    # Robot frame: frame of the stamped command; the laser's mount is TF's base_frame <- the scans'
    # frame (none needed for scans in base_frame). Range: read-only (start-up only).
    base_frame: "base_link"
    # A transform the controller needs (the goal's frame to odom_frame, the scans' frame to
    # base_frame) that TF cannot give for this long, or whose latest is this old (s, node clock),
    # stops the robot: state STALE naming the frame pair, until it comes back. Range: [0.01, 60].
    transform_timeout: 1.0
    # Largest tilt (rad) of the laser's scan plane from the robot's plane, upright or upside down
    # (an upside-down laser's scan is mirrored); scans of a laser tilted more are refused. Range:
    # [0, 1]; read-only (start-up only).
    max_laser_tilt: 0.1
    # A change of the goal frame's transform (a localization correction of map -> odom) that moves
    # the goal in odom_frame by more than this (m) at once is logged as a jump. Range: [0, 100].
    localization_jump_distance: 0.5
