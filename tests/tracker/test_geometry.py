"""One test per formula that would fail if a sign, an index, an order or a square root were
wrong: the ones a mutation campaign (issue 12) found no test for.

Assumptions: conventions of docs/conventions.md (rotation before translation in covariances,
left optical frame, likelihood-weighted pixel noise sigma / likelihood**power).
"""

import numpy as np
import pytest

from f2f_track.tracker.config import NoiseConfig
from f2f_track.tracker.geometry import PixelNoise


def test_a_detections_sigma_grows_with_the_square_root_of_one_over_its_likelihood():
    pn = PixelNoise(NoiseConfig(sigma_px=2.0, likelihood_power=0.5, pcutoff=0.05), px_scale=1.5)
    assert pn.sigma_rect(1.0) == pytest.approx(3.0)
    assert pn.sigma_rect(0.25) == pytest.approx(6.0)  # 1/sqrt(0.25) = 2, not 1/0.25 = 4
    assert pn.sigma_rect(0.01) == pytest.approx(3.0 / np.sqrt(0.05))  # held at the cut-off
