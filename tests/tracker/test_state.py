"""The small named types and what outlives a track: keys unique over the tracker's life, a camera
step as the factors take it.

Assumptions: GTSAM Pose3 tangents rotation first; ``cam2prevcam`` maps current camera points into
the previous camera's frame.
"""

import gtsam
import numpy as np

from f2f_track.motion import CameraMotion
from f2f_track.tracker.state import CameraStep, FrameRef, KeyCounter, ShapeMemory


def test_frame_and_epoch_numbers_are_unique_and_independent():
    keys = KeyCounter()
    frames = [keys.next_frame() for _ in range(5)]
    epochs = [keys.next_epoch() for _ in range(3)]
    assert frames == [0, 1, 2, 3, 4] and epochs == [0, 1, 2] and keys.next_frame() == 5


def test_a_camera_step_is_the_motions_transform_as_a_pose_and_its_covariance():
    T = np.eye(4)
    T[:3, :3] = gtsam.Rot3.Rz(0.3).matrix()
    T[:3, 3] = [0.1, -0.2, 0.05]
    cov = np.diag([1e-4, 2e-4, 3e-4, 1e-3, 2e-3, 3e-3])
    step = CameraStep.of(CameraMotion(T, cov))
    np.testing.assert_allclose(step.cam2prevcam.matrix(), T, atol=1e-12)
    assert step.covariance is cov and CameraStep.of(None) is None


def test_a_frame_reference_reads_by_name():
    ref = FrameRef(7, 0.5)
    assert (ref.i, ref.t_s) == (7, 0.5)


def test_a_new_shape_memory_holds_nothing():
    memory = ShapeMemory()
    assert memory.learned is None and memory.last_estimate is None
