# Controller preset: Clearpath TurtleBot 4 (iRobot Create 3 base) with its RPLIDAR A1M8.
#   ros2 launch pronav_ros controller.launch.py robot:=turtlebot4
#   ros2 launch pronav_ros sim.launch.py robot:=turtlebot4
# Laser: RPLIDAR A1M8 (Slamtec datasheet): 360 deg, 5.5 Hz typical, 0.15-12 m; rplidar_ros with
# angle compensation publishes 720 beams (estimate: 360 x its multiple at 8 k samples/s).
# Every parameter of the node (docs/controller.md) is set; each robot value names its source
# ("estimate" where no maker's figure exists), the others are the node's defaults. The
# simulator's robot is worlds/robots/turtlebot4.yaml; a test checks that they agree.
pronav_controller:
  ros__parameters:

    # --- this robot ---
    # Create 3 maximum speed 0.306 m/s with its safety override off by default (TurtleBot 4 user
    # manual, Hardware: 0.31 m/s; 0.46 m/s unsafe).
    linear_speed: 0.31
    # maximum angular speed 1.90 rad/s (TurtleBot 4 user manual, Hardware).
    max_angular_speed: 1.9
    # estimate: the Create 3 limits its own acceleration (about 0.9 m/s^2 measured by users);
    # turtlebot4_navigation config/nav2.yaml's 2.5 m/s^2 is the planner's, not the base's.
    max_linear_accel: 1.0
    # acc_lim_theta 3.2 rad/s^2 (turtlebot4_navigation config/nav2.yaml).
    max_angular_accel: 3.2
    # xy_goal_tolerance 0.25 m (turtlebot4_navigation config/nav2.yaml).
    goal_tolerance: 0.25
    # the heading of RViz's 2D Goal Pose arrow is reached within this: Nav2's default
    # yaw_goal_tolerance, 0.25 rad (estimate: no maker's figure checked).
    goal_yaw_tolerance: 0.25
    # robot_radius 0.175 m of the costmaps (turtlebot4_navigation config/nav2.yaml); the robot
    # is 341.8 mm across (user manual).
    robot_radius: 0.175
    # the node's default.
    safety_margin: 0.1
    # the node's default, within the A1M8's 12 m.
    active_region: 3.0
    # estimate: the Create 3 takes cmd_vel over the USB-C / Ethernet link from the Raspberry Pi
    # 4, about 0.1 s to the wheels.
    command_latency: 0.1
    # estimate: 3.3 periods of the A1M8's 5.5 Hz.
    scan_timeout: 0.6
    # estimate: a 5.5 Hz scan's stamp lags its arrival by one period, 0.18 s, and more.
    scan_lag_limit: 0.4
    # the Create 3's odometry frame (create3 /odom, frame_id odom).
    odom_frame: "odom"
    # the Create 3's odometry child_frame_id base_link.
    base_frame: "base_link"
    # The laser's mount comes from TF (the robot's description, robot_state_publisher): its
    # driver's frame rplidar_link, at x -0.04 m and yaw 1.5708 rad on the robot.

    # --- the node's defaults (docs/controller.md) ---
    navigation_constant: 3.0
    deviation_angle: 0.0
    los_reference: "start"
    min_linear_speed: 0.05
    heading_gain: 2.0
    heading_tolerance: 0.35
    goal_jump_distance: 1.0
    avoidance_mode: "family"
    progress_timeout: 30.0
    progress_distance: 0.2
    cluster_gap: 0.3
    cluster_size: 0.15
    family_candidates: 36
    path_samples: 16
    moving_obstacles: true
    prediction_horizon: 3.0
    control_frequency: 20.0
    odom_timeout: 0.5
    clock_timeout: 2.0
    use_stamped_cmd_vel: false
    transform_timeout: 1.0
    max_laser_tilt: 0.1
    localization_jump_distance: 0.5
