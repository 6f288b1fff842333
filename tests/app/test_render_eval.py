"""Image replay: folders, videos and ROS bags through a detector and the tracker into a log.

Assumptions: a test ONNX model whose six score maps are the mean brightness of 8x8 cells, so a
bright square in an otherwise dark image is where every keypoint is detected; 640x480 images
through the example rig; bags hold sensor_msgs/Image bgr8 with header stamps.
"""


import numpy as np
import pytest

onnx = pytest.importorskip("onnx")



def test_detect_dive_carries_the_ground_truth(paper_rig):
    import dataclasses

    from f2f_track.app.render_eval import detect_dive
    from f2f_track.sim.scenarios import SCENARIOS, make_scenario

    class Fixed:
        source = "fixed"

        def stereo(self, left, right):
            assert left.shape == (480, 640, 3) and right.shape == (480, 640, 3)
            return np.full((6, 3), 0.5), np.full((6, 3), 0.25)

    sc = make_scenario(dataclasses.replace(SCENARIOS["station_keeping"], duration_s=0.5), paper_rig, seed=1)
    seen = []
    log, seconds, errors = detect_dive(Fixed(), sc, seed=2, frame_callback=lambda j, frame, kl, kr: seen.append(j))
    assert len(log) == sc.t_s.size == len(seen) == seconds.size
    assert errors.size > 0 and (errors > 100).all()  # a detector that answers (0.5, 0.5) everywhere is far off
    np.testing.assert_array_equal(log.body2cam, sc.body2cam)
    assert (log.left == 0.5).all() and (log.right == 0.25).all() and log.meta["detector"] == "fixed"
