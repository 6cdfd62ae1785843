"""vrpc: vision-based reactive planning and control of quadruped robots from LTL tasks.

The packages, from the bottom up: :mod:`vrpc.ltl` (the LTL engine: syntax, Büchi automata),
:mod:`vrpc.world` (maps, scenarios, belief), :mod:`vrpc.robot` (the door between mind and body),
:mod:`vrpc.plan` (offline: TL-RRT*, decomposition), :mod:`vrpc.navigate`, :mod:`vrpc.perceive`,
:mod:`vrpc.control` (gaits, policy, the legged controller), :mod:`vrpc.execute` (the online
executives), :mod:`vrpc.sim`, :mod:`vrpc.mission` and :mod:`vrpc.bench`; :mod:`vrpc.events` holds
the one event type and :mod:`vrpc.errors` the exception root.
"""

from vrpc._version import __version__
from vrpc.errors import VrpcError

__all__ = ["VrpcError", "__version__"]
