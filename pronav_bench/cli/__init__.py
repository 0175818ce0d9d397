"""The development package's `pronav` subcommands (`run`, `demo`, `bench`): see pronav_ros.cli."""
