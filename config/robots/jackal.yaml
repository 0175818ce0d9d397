# Controller preset: Clearpath Jackal UGV with a 270 deg 1081-beam laser at 40 Hz in front (Hokuyo
# UST-10LX; a SICK LMS111 is 541 beams at 50 Hz, the same frame).
#   ros2 launch pronav_ros controller.launch.py robot:=jackal
#   ros2 launch pronav_ros sim.launch.py robot:=jackal
# Laser: Hokuyo UST-10LX (datasheet): 270 deg, 0.25 deg steps = 1081 beams, 40 Hz, 0.06-10 m.
# Every parameter of the node (docs/controller.md) is set; each robot value names its source
# ("estimate" where no maker's figure exists), the others are the node's defaults. The
# simulator's robot is worlds/robots/jackal.yaml; a test checks that they agree.
pronav_controller:
  ros__parameters:

    # --- this robot ---
    # maximum speed 2.0 m/s (Jackal spec sheet; jackal_control config/control.yaml linear.x
    # max_velocity 2.0).
    linear_speed: 2.0
    # jackal_control config/control.yaml angular.z max_velocity 4.0 rad/s.
    max_angular_speed: 4.0
    # estimate: what a 17 kg skid-steer base brakes at on indoor floors (jackal_control
    # config/control.yaml allows 20 m/s^2); the project's barn-real base.
    max_linear_accel: 2.0
    # estimate: skid steering slips well below the 20 rad/s^2 the ROS packages allow; the
    # project's barn-real base.
    max_angular_accel: 6.0
    # the node's default (jackal_navigation: xy_goal_tolerance 0.2 m).
    goal_tolerance: 0.25
    # the heading of RViz's 2D Goal Pose arrow is reached within this: Nav2's default
    # yaw_goal_tolerance, 0.25 rad (estimate: no maker's figure checked).
    goal_yaw_tolerance: 0.25
    # the BARN Challenge's Jackal disc, 0.25 m (jackal_navigation's footprint 0.42 x 0.33 m has
    # a circumradius of 0.267 m; the body is 508 x 430 mm).
    robot_radius: 0.25
    # the node's default.
    safety_margin: 0.1
    # the node's default, within the laser's 10 m.
    active_region: 3.0
    # estimate: the MCU's velocity loop and the serial link, about 0.1 s from cmd_vel to the
    # wheels.
    command_latency: 0.1
    # the node's default: 20 periods of the 40 Hz laser.
    scan_timeout: 0.5
    # the node's default.
    scan_lag_limit: 0.3
    # jackal_control / robot_localization odom_frame odom.
    odom_frame: "odom"
    # jackal_control base_frame_id base_link.
    base_frame: "base_link"
    # The laser's mount comes from TF (the robot's description, robot_state_publisher): its
    # driver's frame front_laser, at x 0.12 m and yaw 0.0 rad on the robot.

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
