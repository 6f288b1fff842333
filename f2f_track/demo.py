"""The demo: shipped simulated dives, replayed through every method (``make demo``).

The logs in ``examples/data/`` were written by ``f2f-track simulate`` (see examples/data/README.md)
and carry their rig and ground truth, so the demo needs nothing but the repository.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["DEFAULT_RIG", "DEMO_LOGS", "REPO"]

REPO = Path(__file__).resolve().parent.parent
DEFAULT_RIG = REPO / "calib" / "paper_640x480.yaml"
#: replayed by ``f2f-track demo``, in this order
DEMO_LOGS = (REPO / "examples" / "data" / "side_on_10px.jsonl", REPO / "examples" / "data" / "occluded_2px.jsonl")
