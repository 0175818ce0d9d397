"""The simulator: a pure engine (world, ray casting, kinematics, episodes) and its ROS node."""
