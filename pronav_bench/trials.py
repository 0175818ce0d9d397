"""Variants of the navigator that the bench measures before they may become the default."""

from __future__ import annotations

from pronav_core.baselines import RobotLimits
from pronav_core.navigation.config import config_for_robot
from pronav_core.navigation.evasion import EvasionTunables
from pronav_core.navigation.navigator import Navigator, NavigatorTunables


def evading_family(limits: RobotLimits) -> Navigator:
    """The family mode with active evasion on (`EvasionTunables.enabled`)."""
    tunables = NavigatorTunables(evasion=EvasionTunables(enabled=True))
    return Navigator(config_for_robot(limits, "family"), tunables)


TRIALS = {"pronav-evasion": evading_family}
"""Trial variants by name: never a default, never in `pronav run`."""
