"""pronav_core: the mathematics of proportional navigation for wheeled robots, free of ROS.

Belkhouche F. and Belkhouche B., "Wheeled mobile robot navigation using proportional
navigation", Advanced Robotics 21(3-4), 2007. Every function names the equation it implements.
"""
