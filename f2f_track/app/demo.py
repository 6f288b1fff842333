"""The demo: shipped simulated dives, replayed through every method (``make demo``).

The logs in ``examples/data/`` were written by ``f2f-track simulate`` (see examples/data/README.md)
and carry their rig and ground truth, so the demo needs nothing but the package (:mod:`f2f_track.io.shipped`).
"""

from __future__ import annotations

from f2f_track.io.shipped import shipped

__all__ = ["DEMO_LOGS"]

#: replayed by ``f2f-track demo``, in this order
DEMO_LOGS = (shipped("examples", "side_on_10px.jsonl"), shipped("examples", "occluded_2px.jsonl"))
