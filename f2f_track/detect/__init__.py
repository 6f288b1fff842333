"""Keypoints from images: the :class:`Detector` the tracker and the applications consume, its
backends and the shipped models.

- :mod:`.base`: the :class:`Detector` protocol;
- :mod:`.models`: the shipped models and :func:`load_detector`, which opens any model by its card;
- the backends, one module each: :mod:`.heatmap` (an ONNX score-map network decoded as
  DeepLabCut does, e.g. the render-trained model), :mod:`.movenet` (MoveNet Thunder, the default
  for real images), :mod:`.blazepose` (BlazePose);
- what the backends share: :mod:`.cards` (model cards, checked model files), :mod:`.regions`
  (regions of interest, the stream's region tracking), :mod:`.imaging` (white balance).

The simulated detector of the closed-loop and accuracy benches is an error model applied to
true projections, not to images: :mod:`f2f_track.sim.detector`.
"""

from f2f_track.detect.base import Detector
from f2f_track.detect.cards import card_path
from f2f_track.detect.heatmap import KeypointDetector, ModelCard, decode
from f2f_track.detect.models import DEFAULT_MODEL, MODELS_DIR, RENDER_MODEL, load_detector

__all__ = ["Detector", "load_detector", "DEFAULT_MODEL", "RENDER_MODEL", "MODELS_DIR", "KeypointDetector",
           "ModelCard", "decode", "card_path"]  # fmt: skip
