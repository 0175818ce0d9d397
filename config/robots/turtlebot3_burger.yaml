# Controller preset: ROBOTIS TurtleBot3 Burger with its LDS-01 (LDS-02: same frame and rate,
# 0.16-8 m).
#   ros2 launch pronav_ros controller.launch.py robot:=turtlebot3_burger
#   ros2 launch pronav_ros sim.launch.py robot:=turtlebot3_burger
# Laser: LDS-01 (e-manual, LDS-01 spec; hls_lfcd_lds_driver): 360 beams, 1 deg, 5 Hz (300 rpm),
# 0.12-3.5 m.
# Every parameter of the node (docs/controller.md) is set; each robot value names its source
# ("estimate" where no maker's figure exists), the others are the node's defaults. The
# simulator's robot is worlds/robots/turtlebot3_burger.yaml; a test checks that they agree.
pronav_controller:
  ros__parameters:

    # --- this robot ---
    # maximum translational velocity 0.22 m/s (TurtleBot3 e-manual, Specifications, Burger).
    linear_speed: 0.22
    # maximum rotational velocity 2.84 rad/s (162.72 deg/s; e-manual, Specifications, Burger).
    max_angular_speed: 2.84
    # acc_lim_x / decel_lim_x 2.5 m/s^2 and velocity_smoother max_accel (turtlebot3_navigation2
    # param/burger.yaml); the e-manual gives none.
    max_linear_accel: 2.5
    # acc_lim_theta 3.2 rad/s^2 (turtlebot3_navigation2 param/burger.yaml).
    max_angular_accel: 3.2
    # xy_goal_tolerance 0.25 m (turtlebot3_navigation2 param/burger.yaml).
    goal_tolerance: 0.25
    # the heading of RViz's 2D Goal Pose arrow is reached within this: Nav2's default
    # yaw_goal_tolerance, 0.25 rad (estimate: no maker's figure checked).
    goal_yaw_tolerance: 0.25
    # robot_radius 0.105 m of the costmaps (turtlebot3_navigation2 param/burger.yaml); the base
    # is 138 x 178 mm (e-manual).
    robot_radius: 0.105
    # the node's default, within the LDS-01's 3.5 m range.
    active_region: 3.0
    # estimate: OpenCR's motor loop and the serial link to the Raspberry Pi, about 0.1 s from
    # cmd_vel to the wheels.
    command_latency: 0.1
    # estimate: 3.5 periods of the 5 Hz LDS-01, so that one late scan does not stop the robot.
    scan_timeout: 0.7
    # estimate: a 5 Hz scan's stamp (its first beam) lags its arrival by one period, 0.2 s, and
    # more.
    scan_lag_limit: 0.4
    # turtlebot3_node's odometry frame_id (turtlebot3_bringup param/burger.yaml
    # odometry.frame_id).
    odom_frame: "odom"
    # turtlebot3_node's odometry child_frame_id (odometry.child_frame_id: base_footprint).
    base_frame: "base_footprint"
    # The laser's mount comes from TF (the robot's description, robot_state_publisher): its
    # driver's frame base_scan, at x -0.032 m and yaw 0.0 rad on the robot.

    # --- the node's defaults (docs/controller.md) ---
    navigation_constant: 3.0
    deviation_angle: 0.0
    los_reference: "start"
    min_linear_speed: 0.05
    heading_gain: 2.0
    heading_tolerance: 0.35
    goal_jump_distance: 1.0
    safety_margin: 0.1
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
