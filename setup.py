"""ament_python package pronav_ros: nodes, numerics (pronav_core) and simulator (sim_node)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "pronav_ros"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(
        include=[
            "pronav_ros",
            "pronav_ros.*",
            "pronav_core",
            "pronav_core.*",
            "sim_node",
            "sim_node.*",
        ]
    ),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (
            f"share/{PACKAGE}/config",
            glob("config/*.yaml") + glob("config/*.rviz") + glob("config/*.json"),
        ),
        (f"share/{PACKAGE}/config/robots", glob("config/robots/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/worlds", glob("worlds/*.yaml")),
        (f"share/{PACKAGE}/worlds/robots", glob("worlds/robots/*.yaml")),
        (f"share/{PACKAGE}/worlds/barn", glob("worlds/barn/*")),
        (f"share/{PACKAGE}/worlds/dynabarn", glob("worlds/dynabarn/*")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="pronav_ros maintainers",
    maintainer_email="maintainers@pronav-ros.org",
    description="Proportional navigation for wheeled mobile robots on ROS 2 Jazzy",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "pronav = pronav_ros.cli:main",
            "recorder = pronav_ros.recorder_node:main",
            "controller = pronav_ros.controller_node:main",
            "managed_controller = pronav_ros.managed_controller_node:main",
            "simulator = pronav_ros.simulator_node:main",
            "viewer = pronav_ros.viewer_node:main",
        ],
    },
)
