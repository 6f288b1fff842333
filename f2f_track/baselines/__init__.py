"""What the tracker is measured against, apart from the product: the published per-frame method
(:mod:`.per_frame`), a constant-velocity Kalman filter on the triangulated keypoints
(:mod:`.kalman`), and every estimator by name behind one interface (:mod:`.methods`).
"""
