"""pronav_ros: ROS 2 nodes (thin adapters over pronav_core) and the `pronav` command line."""
