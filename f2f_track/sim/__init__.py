"""Synthetic divers with ground truth: canonical poses, motion, and a detector error model."""

from f2f_track.sim.poses import CANONICAL_POSES, canonical_body2cam

__all__ = ["CANONICAL_POSES", "canonical_body2cam"]
