"""The paper's equations, each function naming the one it implements (docs/paper.md lists them).

Belkhouche F. and Belkhouche B., "Wheeled mobile robot navigation using proportional navigation",
Advanced Robotics 21(3-4), 2007. Here: kinematics (1)-(18), the law (19)-(24), its closed-form path
and reachability (25)-(44), the initial condition (35)-(38). Also predetermined paths (50),
obstacles, cones and the polar histogram (45)-(51), and the switch (54).
"""
