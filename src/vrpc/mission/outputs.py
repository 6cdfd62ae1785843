"""An output folder that is safe to write a run into (``--out DIR``, ``--overwrite``).

A folder that already holds another run's outputs is refused unless the caller says to
overwrite; then exactly those files are removed first, so no stale file of the other run stays
beside the new ones. Other files in the folder are left alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from vrpc.errors import VrpcError

RUN_OUTPUTS = ("summary.json", "events.jsonl", "trajectory.png", "nba_timeline.png", "log.mcap",
               "video.mp4")
"""The files a mission run writes."""

WALK_OUTPUTS = ("summary.json", "details.json", "velocity.png", "contacts.png")
"""The files a walk writes."""


def prepare_output_dir(path: str | Path, *, overwrite: bool = False,
                       ours: Sequence[str] = RUN_OUTPUTS, option: str = "--out") -> Path:
    """Make ``path`` a folder ready for a run's outputs.

    Args:
        path: The folder (created with its parents when missing).
        overwrite: Remove the files of ``ours`` found there instead of refusing.
        ours: The names of the files a run writes.
        option: How the user named the folder (for the error line).

    Raises:
        VrpcError: the path is a file, cannot be created or written, or holds outputs of another
            run and ``overwrite`` is false.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise VrpcError(f"{option} {p}: exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise VrpcError(f"{option} {p}: cannot create the folder: {exc.strerror}") from None
    probe = p / ".vrpc-write-test"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise VrpcError(f"{option} {p}: cannot write there: {exc.strerror}") from None
    found = [name for name in ours if (p / name).exists()]
    if found and not overwrite:
        raise VrpcError(f"{option} {p}: holds another run's outputs ({', '.join(found)}); give "
                        "--overwrite to replace them, or another folder")
    for name in found:
        try:
            (p / name).unlink()
        except OSError as exc:
            raise VrpcError(f"{option} {p}: cannot remove {name}: {exc.strerror}") from None
    return p


__all__ = ["RUN_OUTPUTS", "WALK_OUTPUTS", "prepare_output_dir"]
