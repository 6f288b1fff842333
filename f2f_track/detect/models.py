"""The shipped models and the one way to open a model file: :func:`load_detector`.

A model is a card (``x.card.yaml``, models/README.md) and its ONNX file(s). The card's ``kind``
names the backend: ``movenet`` (:mod:`.movenet`), ``blazepose`` (:mod:`.blazepose`), or none:
a heatmap network read with its ``.onnx`` file (:mod:`.heatmap`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from f2f_track.detect.base import Detector
from f2f_track.detect.blazepose import BlazePoseCard, BlazePoseDetector
from f2f_track.detect.cards import card_path
from f2f_track.detect.heatmap import KeypointDetector, ModelCard
from f2f_track.detect.movenet import MoveNetCard, MoveNetDetector
from f2f_track.errors import DetectorError
from f2f_track.io.safe_yaml import load_yaml
from f2f_track.io.shipped import shipped

__all__ = ["MODELS_DIR", "DEFAULT_MODEL", "RENDER_MODEL", "load_detector"]

MODELS_DIR = shipped("models")
#: The default model for real images: MoveNet SinglePose Thunder (models/README.md).
DEFAULT_MODEL = MODELS_DIR / "movenet_thunder.card.yaml"
#: The render-trained model of the synthetic demo (fails on real photos: models/README.md).
RENDER_MODEL = MODELS_DIR / "f2f_diver_small.onnx"


def load_detector(model_path=None, providers: Sequence[str] = ("CPUExecutionProvider",)) -> Detector:
    """Read a model and its card: ``x.onnx`` with ``x.card.yaml`` beside it, or a card
    (``.card.yaml``) naming its model files.

    Parameters
    ----------
    model_path : str or Path, optional
        Default: the default model for real images (:data:`DEFAULT_MODEL`, MoveNet Thunder).
    providers : sequence of str
        onnxruntime execution providers.

    Returns
    -------
    Detector
        A :class:`~f2f_track.detect.movenet.MoveNetDetector` for a card of ``kind: movenet``, a
        :class:`~f2f_track.detect.blazepose.BlazePoseDetector` for ``kind: blazepose``, else a
        :class:`~f2f_track.detect.heatmap.KeypointDetector`.

    Raises
    ------
    DetectorError
        No such file, an unreadable or invalid card, a model file that is not the card's.
    """
    import yaml

    model_path = DEFAULT_MODEL if model_path is None else Path(model_path)
    if not model_path.is_file():
        raise DetectorError(f"{model_path}: no such model file")
    cpath = model_path if model_path.name.endswith(".card.yaml") else card_path(model_path)
    try:
        doc = load_yaml(cpath.read_text(encoding="utf-8"))
    except OSError as exc:
        raise DetectorError(f"{cpath}: cannot read the model card ({exc})") from None
    except yaml.YAMLError as exc:
        raise DetectorError(f"{cpath}: invalid YAML ({exc})") from None
    kind = doc.get("kind") if isinstance(doc, dict) else None
    if kind == "movenet":
        return MoveNetDetector.from_card(MoveNetCard.from_dict(doc, str(cpath)), cpath.parent, str(cpath), providers)
    if kind == "blazepose":
        return BlazePoseDetector.from_card(BlazePoseCard.from_dict(doc, str(cpath)), cpath.parent, str(cpath),
                                           providers)  # fmt: skip
    if model_path == cpath:
        raise DetectorError(f"{cpath}: a card of a one-network model is read with its .onnx file; give that")
    return KeypointDetector.open(model_path, ModelCard.from_dict(doc, str(cpath)), providers)
