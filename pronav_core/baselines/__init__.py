"""Baseline controllers a user would pick instead of PN, all on the same Controller protocol.

Pure pursuit with stop (the law (19) with N = 1), an artificial potential field, and the dynamic
window approach (Fox, Burgard, Thrun 1997). They see the same Observation as the navigator.
"""

from pronav_core.baselines.common import BaselineConfigError, RobotLimits
from pronav_core.baselines.dwa import DwaConfig, DynamicWindow
from pronav_core.baselines.potential_field import PotentialField, PotentialFieldConfig
from pronav_core.baselines.pure_pursuit import PurePursuit, PurePursuitConfig

__all__ = [
    "BaselineConfigError",
    "DwaConfig",
    "DynamicWindow",
    "PotentialField",
    "PotentialFieldConfig",
    "PurePursuit",
    "PurePursuitConfig",
    "RobotLimits",
]
