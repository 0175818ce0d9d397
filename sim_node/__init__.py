"""The simulator engine, free of ROS: worlds, ray casting, motion, contacts and closed-loop runs.

Its ROS node is pronav_ros.simulator_node, an adapter like the controller node.
"""
