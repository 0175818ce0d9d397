"""Controllers by name: the navigator in its modes and the baselines, built for a robot's limits.

`pronav run`, `pronav bench` and the tests pick controllers here, so that every one of them sees
the same limits and the same Observation. A factory takes RobotLimits and returns a fresh
Controller.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType

from pronav_core.baselines import (
    DwaConfig,
    DynamicWindow,
    PotentialField,
    PotentialFieldConfig,
    PurePursuit,
    PurePursuitConfig,
    RobotLimits,
)
from pronav_core.navigation.config import config_for_robot
from pronav_core.navigation.navigator import Navigator
from pronav_core.types import Controller

ControllerFactory = Callable[[RobotLimits], Controller]


class UnknownControllerError(KeyError):
    """A controller name that the registry does not know."""

    def __str__(self) -> str:
        return str(self.args[0])


def _pronav(avoidance_mode: str | None) -> ControllerFactory:
    def factory(limits: RobotLimits) -> Controller:
        return Navigator(config_for_robot(limits, avoidance_mode))

    return factory


def _pure_pursuit(limits: RobotLimits) -> Controller:
    return PurePursuit(PurePursuitConfig(limits=limits))


def _potential_field(limits: RobotLimits) -> Controller:
    return PotentialField(PotentialFieldConfig(limits=limits))


def _dwa(limits: RobotLimits) -> Controller:
    return DynamicWindow(DwaConfig(limits=limits))


CONTROLLERS: Mapping[str, ControllerFactory] = MappingProxyType(
    {
        "pronav": _pronav(None),
        "pronav-paper": _pronav("paper"),
        "pronav-family": _pronav("family"),
        "pure-pursuit": _pure_pursuit,
        "potential-field": _potential_field,
        "dwa": _dwa,
    }
)
DEFAULT_CONTROLLER = "pronav"
# What `pronav bench` compares when no --controller is given.
BENCH_CONTROLLERS = ("pronav-paper", "pronav-family", "pure-pursuit", "potential-field", "dwa")


def make_controller(name: str, limits: RobotLimits) -> Controller:
    """A fresh controller `name` for a robot with `limits`."""
    try:
        factory = CONTROLLERS[name]
    except KeyError:
        known = ", ".join(CONTROLLERS)
        raise UnknownControllerError(f"unknown controller {name!r} (known: {known})") from None
    return factory(limits)
