"""The geometry every stage stands on: one camera (:mod:`.camera`), the stereo rig
(:mod:`.rig`), triangulation of both views' keypoints (:mod:`.stereo`), the seed paper's body
frame and its face-to-face pose (:mod:`.body`), and SE(3) helpers in the IBVS order
(:mod:`.se3`). Frames, units and orders: docs/conventions.md.
"""
