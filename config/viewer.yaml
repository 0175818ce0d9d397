# Parameters of the viewer node (pronav_viewer), with their defaults.
#   ros2 run pronav_ros viewer --ros-args --params-file config/viewer.yaml
# Both are read-only: set them at start-up. This file, the node's table
# (pronav_ros/viewer_node.py) and docs/views.md agree: a test checks names and defaults.
pronav_viewer:
  ros__parameters:
    # TCP port of the Foxglove WebSocket server (ws://host:port). Range: [1, 65535].
    port: 8765
    # Address the server listens on; 127.0.0.1 keeps it to this machine.
    host: "127.0.0.1"
