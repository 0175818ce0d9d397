# Parameters of the recorder node (node name pronav_recorder), with their defaults.
#   ros2 run pronav_ros recorder --ros-args --params-file config/recorder.yaml
# All are read-only: set them at start-up. This file, the node's table
# (pronav_ros/recorder_node.py) and the README table agree: a test checks names and defaults.
pronav_recorder:
  ros__parameters:
    # Comma-separated topics to record; relative names resolve in the recorder's namespace.
    topics: "odom,scan,goal_pose,cmd_vel,/clock,/tf,/tf_static,/pronav_controller/state,/pronav_controller/plan,/pronav_controller/subgoal,/pronav_controller/diagnostics"
    # Comma-separated nodes whose parameters are stored as <node>/parameters (std_msgs/String,
    # JSON), so that a bag replays with the parameters of the run.
    parameter_nodes: "/pronav_controller,/pronav_simulator"
    # Bag directory to create; empty = bags/<YYYYmmdd_HHMMSS> under the working directory.
    output: ""
    # Length (s, steady clock) of each part of the bag: a SIGKILL loses at most the last
    # split_seconds + 0.1 s of messages, plus those that arrive while a part closes.
    # Range: [0.1, 3600].
    split_seconds: 5.0
    # Seconds between looks at the graph for publishers of topics not yet subscribed.
    # Range: [0.01, 60].
    discovery_period: 0.5
    # zstd-compressed MCAP chunks (rosbag2's storage compression; ros2 bag and Foxglove read it).
    compress: true
