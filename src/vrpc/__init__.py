"""vrpc: vision-based reactive planning and control of quadruped robots from LTL tasks.

The packages, from the bottom up: :mod:`vrpc.ltl` (LTL and Büchi automata), :mod:`vrpc.world`
(maps, scenarios, belief), :mod:`vrpc.plan` (TL-RRT*, decomposition, navigation, the reactive
executive), :mod:`vrpc.robot` (the door between mind and body), :mod:`vrpc.perceive`,
:mod:`vrpc.control`, :mod:`vrpc.sim`, :mod:`vrpc.mission` and :mod:`vrpc.bench`.
"""

from vrpc.errors import VrpcError

__version__ = "0.1.0"
__all__ = ["VrpcError", "__version__"]
