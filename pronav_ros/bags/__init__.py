"""Bags: rosbag2 (MCAP, metadata version 9) writing, reading, replay; free of rclpy.

Modules, one concern each, as rosbags does it:
- `errors`: BagError;
- `topics`: names, types and offered QoS of what a run records;
- `writer`: a bag written in parts of `split_seconds`;
- `reader`: every message of a bag, counted against the bag's own counts;
- `convert`: core values as rosbags messages;
- `episode`: EpisodeBagWriter for `run_episode(on_step=...)`;
- `replay`: a bag's inputs through the controller's own ControlSupervisor and navigator, each
  command fed the inputs it answered, its commands compared;
- `run_data`: a recorded run as arrays, for `pronav plot` and `pronav bag-info`.
"""
