"""What `ros2 launch PACKAGE FILE name:=value ...` does (ros2cli is not installed): the file
found in the package's share folder through the ament index, included with the arguments, run
by a `launch.LaunchService` until SIGINT; exits with the service's status. SIGINT is a user's
Ctrl-C even when the runner's parent left it ignored (a job started in the background of a
script without job control): launch only listens for a signal Python is not ignoring.

Usage: launch_runner.py PACKAGE FILE [name:=value ...]
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription, LaunchService
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import AnyLaunchDescriptionSource


def main() -> int:
    signal.signal(signal.SIGINT, signal.default_int_handler)
    package, file_name, *arguments = sys.argv[1:]
    path = Path(get_package_share_directory(package)) / "launch" / file_name
    pairs = [argument.split(":=", 1) for argument in arguments]
    service = LaunchService(argv=arguments, noninteractive=True)
    include = IncludeLaunchDescription(
        AnyLaunchDescriptionSource(str(path)),
        launch_arguments=[(name, value) for name, value in pairs],
    )
    service.include_launch_description(LaunchDescription([include]))
    return service.run()


if __name__ == "__main__":
    sys.exit(main())
