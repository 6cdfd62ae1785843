"""The ``--faults`` option of ``vrpc run`` and ``vrpc bench``: sensor faults from the command line.

``--faults miss=0.3,fp=1,depth=0.05,drop=0.2,pose=0.01,confuse=0.05`` sets the keys given (see
:data:`vrpc.world.faults.FAULT_KEYS`) on top of the scenario's ``faults:`` block; a bad key or value
is one ``vrpc: error: --faults: ...`` line with exit code 2.
"""

from __future__ import annotations

import argparse

from vrpc.world.faults import FAULT_KEYS, Faults, parse_faults


def add_option(p: argparse.ArgumentParser) -> None:
    """Add ``--faults KEY=VALUE,...`` to a command."""
    keys = "; ".join(f"{k}: {v.meaning} [{v.lo:g}, {v.hi:g}{')' if v.hi_open else ']'}"
                     for k, v in FAULT_KEYS.items())
    p.add_argument("--faults", default=None, metavar="KEY=VALUE,...",
                   help=f"sensor faults, on top of the scenario's faults: block ({keys}); "
                        "'none' clears them")


def resolve(text: str | None, scenario_faults: Faults) -> Faults:
    """The faults of a run: the scenario's, with the keys that ``--faults`` gives replaced.

    ``none`` clears every fault.

    Raises:
        VrpcError: for a bad ``--faults`` text.
    """
    if text is None:
        return scenario_faults
    faults, given = parse_faults(text)
    if not given:
        return Faults()
    return scenario_faults.updated(faults, given)
