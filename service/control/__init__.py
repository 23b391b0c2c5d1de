"""Pure controller core of Zhao (2018): numpy and floats only, no I/O, no clocks."""

from service.control.config import PRESETS, ControllerConfig, preset
from service.control.controller import Controller, ControllerDiverged, ControllerInputError, ControlOutput
from service.control.reference import CirclePath, Path, PathSample, WaypointPath

__all__ = [
    "PRESETS",
    "CirclePath",
    "ControlOutput",
    "Controller",
    "ControllerConfig",
    "ControllerDiverged",
    "ControllerInputError",
    "Path",
    "PathSample",
    "WaypointPath",
    "preset",
]
