"""vrpc.navigate: getting to a goal on the known map, around what the camera sees.

* :class:`FreeGrid`: the map rasterised for the robot's footprint, with grid shortest paths and
  :class:`GeodesicField` distance fields (also used by TL-RRT* to aim its samples);
* :class:`Navigator`: paths, the blocked-path test, pure-pursuit following;
* :class:`Avoidance`: keep-out discs around people and objects, evasion of walkers.
"""

from vrpc.navigate.avoid import Avoidance, AvoidConfig
from vrpc.navigate.grid import FreeGrid, GeodesicField
from vrpc.navigate.navigator import DynamicObstacle, NavConfig, Navigator, NavStatus

__all__ = [
    "AvoidConfig",
    "Avoidance",
    "DynamicObstacle",
    "FreeGrid",
    "GeodesicField",
    "NavConfig",
    "NavStatus",
    "Navigator",
]
