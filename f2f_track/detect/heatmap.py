"""The heatmap backend: an ONNX score-map network, decoded as DeepLabCut decodes its own (the
render-trained model of the synthetic demo is one).

``f2f_track.detect.load_detector("models/x.onnx")`` reads the model and its card ``models/x.card.yaml``
(see :class:`ModelCard` and models/README.md). Calling the detector on one image, or on both
views of a frame (one inference call), returns (6, 3) ``(u_px, v_px, likelihood)`` per image in
raw pixels of that image, in :data:`~f2f_track.keypoints.KEYPOINTS` order.

Decoding (../shared/FORMATS.md): score maps at ``stride``, either DeepLabCut's TensorFlow layout
``(B, H', W', K)`` (already sigmoided) or its PyTorch layout ``(B, K, H', W')`` (scores in
[0, 1]); the argmax cell ``(row, col)`` of keypoint k gives ``x = col * stride + stride / 2 +
dx``, ``y = row * stride + stride / 2 + dy``, with ``(dx, dy)`` the location refinement at that
cell times ``locref_stdev`` when the model has one (channels ``dx_0, dy_0, dx_1, dy_1, ...`` in
the same layout), else a quadratic fit of the peak and its two neighbours along each axis. The
likelihood is the score at the argmax; keypoints are returned whatever their likelihood, and
consumers drop those below ``pcutoff`` (the card's, or the tracker's own).

onnxruntime is imported when a model is loaded, not with the package.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import MISSING, dataclass, field, fields

import cv2
import numpy as np

from f2f_track.errors import DetectorError
from f2f_track.keypoints import KEYPOINTS, BodypartMap

__all__ = ["LAYOUTS", "ModelCard", "KeypointDetector", "decode", "MAX_INPUT_PX"]

LAYOUTS = ("tensorflow", "pytorch")
#: A network input larger than this a side is not a keypoint model's (and would allocate gigabytes).
MAX_INPUT_PX = 4096


@dataclass(frozen=True)
class ModelCard:
    """What a keypoint model needs to be used, read from the YAML file beside it.

    Attributes
    ----------
    input_size : (int, int)
        Network input ``(width_px, height_px)``; images are resized to it, keeping their aspect
        ratio with padding (``letterbox``) or not.
    input_layout : str
        ``"NCHW"`` or ``"NHWC"``.
    channel_order : str
        ``"RGB"`` or ``"BGR"`` (images come in as OpenCV's BGR).
    mean, std : (float, float, float)
        Normalisation in the network's channel order: ``(pixel / 255 - mean) / std``.
    output_layout : str
        ``"tensorflow"`` ``(B, H', W', K)`` or ``"pytorch"`` ``(B, K, H', W')``.
    stride : float
        Input pixels per score-map cell.
    bodyparts : sequence of str
        The model's K outputs, in order.
    mapping : dict
        ``{bodypart: keypoint}`` onto :data:`KEYPOINTS` (see :class:`~f2f_track.BodypartMap`);
        by default the bodyparts carry those names.
    scores_output, locref_output : str, str or None
        Output tensor names; no ``locref_output`` means no location refinement.
    locref_stdev : float
        Multiplies the refinement (DeepLabCut's default 7.2801).
    letterbox : bool
    pcutoff : float
        The likelihood below which the model's authors do not trust a keypoint.
    name, description : str
        Free text: what the model is, what it was trained on, how well it does (models/README.md).
    """

    input_size: tuple[int, int]
    input_layout: str
    channel_order: str
    mean: tuple[float, float, float]
    std: tuple[float, float, float]
    output_layout: str
    stride: float
    bodyparts: tuple[str, ...]
    scores_output: str
    locref_output: str | None = None
    locref_stdev: float = 7.2801
    mapping: dict = field(default_factory=dict)
    letterbox: bool = True
    pcutoff: float = 0.05
    name: str = ""
    description: str = ""

    @classmethod
    def from_dict(cls, d: dict, source: str = "card") -> ModelCard:
        """Build and check a card; a DetectorError names the missing or malformed field."""
        if not isinstance(d, dict):
            raise DetectorError(f"{source}: expected a mapping of card fields")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise DetectorError(f"{source}: unknown card fields {unknown}")
        missing = [f.name for f in fields(cls) if _required(f) and f.name not in d]
        if missing:
            raise DetectorError(f"{source}: missing card field(s) {missing}")
        try:
            typed = {"input_size": tuple(int(v) for v in d["input_size"]), "mean": tuple(float(v) for v in d["mean"]),
                     "std": tuple(float(v) for v in d["std"]), "bodyparts": tuple(str(b) for b in d["bodyparts"]),
                     "stride": float(d["stride"])}  # fmt: skip
            card = cls(**{**d, **typed})
        except (TypeError, ValueError, OverflowError) as exc:
            raise DetectorError(f"{source}: malformed card ({exc})") from None
        card._check(source)
        return card

    def _check(self, source: str) -> None:
        checks = [
            ("input_size", len(self.input_size) == 2 and 0 < min(self.input_size) <= max(self.input_size)
             <= MAX_INPUT_PX, f"two positive integers (w, h) up to {MAX_INPUT_PX}"),
            ("input_layout", self.input_layout in ("NCHW", "NHWC"), "'NCHW' or 'NHWC'"),
            ("channel_order", self.channel_order in ("RGB", "BGR"), "'RGB' or 'BGR'"),
            ("mean", len(self.mean) == 3 and np.isfinite(self.mean).all(), "three finite numbers"),
            ("std", len(self.std) == 3 and np.isfinite(self.std).all() and min(self.std) > 0,
             "three positive finite numbers"),
            ("output_layout", self.output_layout in LAYOUTS, f"one of {LAYOUTS}"),
            ("stride", np.isfinite(self.stride) and self.stride > 0, "positive"),
            ("bodyparts", 0 < len(set(self.bodyparts)) == len(self.bodyparts), "distinct names"),
            ("locref_stdev", np.isfinite(self.locref_stdev) and self.locref_stdev > 0, "positive"),
            ("pcutoff", 0 < self.pcutoff <= 1, "in (0, 1]: the tracker weights a detection by its likelihood"),
        ]  # fmt: skip
        for name, ok, want in checks:
            if not ok:
                raise DetectorError(f"{source}: card field {name!r} = {getattr(self, name)!r}, expected {want}")
        try:
            BodypartMap(self.mapping or {k: k for k in KEYPOINTS}, self.bodyparts)
        except Exception as exc:  # KeypointError: the map names a bodypart the model lacks
            raise DetectorError(f"{source}: card field 'mapping': {exc}") from None


def _required(f) -> bool:
    return f.default is MISSING and f.default_factory is MISSING


def _refine_quadratic(left: float, mid: float, right: float) -> float:
    """Offset (cells, in [-0.5, 0.5]) of the vertex of the parabola through three samples."""
    denom = left - 2.0 * mid + right
    if denom >= 0.0:  # not a strict maximum: no refinement
        return 0.0
    return float(np.clip(0.5 * (left - right) / denom, -0.5, 0.5))


def decode(scores: np.ndarray, locref: np.ndarray | None, stride: float, locref_stdev: float = 7.2801
           ) -> np.ndarray:  # fmt: skip
    """Keypoints (K, 3) ``(x, y, score)`` in network-input pixels from one image's score maps.

    Parameters
    ----------
    scores : array, shape (K, H', W')
        Score maps in [0, 1], channel first.
    locref : array, shape (2K, H', W'), optional
        Location refinement ``dx_0, dy_0, dx_1, ...`` (multiplied by ``locref_stdev``).
    """
    K, Hs, Ws = scores.shape
    out = np.empty((K, 3))
    flat = scores.reshape(K, -1).argmax(axis=1)
    for k in range(K):
        r, c = divmod(int(flat[k]), Ws)
        s = scores[k]
        if locref is not None:
            dx, dy = locref[2 * k, r, c] * locref_stdev, locref[2 * k + 1, r, c] * locref_stdev
        else:
            dx = stride * (_refine_quadratic(s[r, c - 1], s[r, c], s[r, c + 1]) if 0 < c < Ws - 1 else 0.0)
            dy = stride * (_refine_quadratic(s[r - 1, c], s[r, c], s[r + 1, c]) if 0 < r < Hs - 1 else 0.0)
        out[k] = (c * stride + stride / 2 + dx, r * stride + stride / 2 + dy, s[r, c])
    return out


@dataclass(frozen=True)
class _Fit:
    """How an image was fitted into the network input: ``net = raw * scale + pad``."""

    scale_x: float
    scale_y: float
    pad_x: float
    pad_y: float


class KeypointDetector:
    """An ONNX keypoint model with its card.

    Raises
    ------
    DetectorError
        Missing model or card, card fields missing or malformed, a model whose inputs or outputs
        do not match its card (names, ranks, number of bodyparts), an image that is not an
        (H, W, 3) uint8 array, or two views of different sizes.
    """

    def __init__(self, session, card: ModelCard, source: str = "model"):
        self.session, self.card, self.source = session, card, source
        self._map = BodypartMap(card.mapping or {k: k for k in KEYPOINTS}, card.bodyparts)
        inputs = session.get_inputs()
        if len(inputs) != 1:
            raise DetectorError(f"{source}: expected one input tensor, the model has {len(inputs)}")
        self._input = inputs[0].name
        shape = inputs[0].shape
        if len(shape) != 4:
            raise DetectorError(
                f"{source}: input {self._input!r} has rank {len(shape)}, expected 4 ({card.input_layout})"
            )
        self._fixed_batch = shape[0] if isinstance(shape[0], int) else None
        W, H = card.input_size
        want = (3, H, W) if card.input_layout == "NCHW" else (H, W, 3)
        for axis, (got, expected) in enumerate(zip(shape[1:], want, strict=True), start=1):
            if isinstance(got, int) and got != expected:
                raise DetectorError(f"{source}: input {self._input!r} has shape {list(shape)}, the card says "
                                    f"{card.input_layout} {card.input_size[0]}x{card.input_size[1]} (axis {axis}: "
                                    f"{got}, expected {expected})")  # fmt: skip
        names = {o.name for o in session.get_outputs()}
        for role, name in (("scores_output", card.scores_output), ("locref_output", card.locref_output)):
            if name is not None and name not in names:
                raise DetectorError(
                    f"{source}: card field {role!r} = {name!r} is not among the outputs {sorted(names)}"
                )
        self._outputs = [card.scores_output] + ([card.locref_output] if card.locref_output else [])

    @classmethod
    def open(cls, model_path, card: ModelCard, providers: Sequence[str] = ("CPUExecutionProvider",)
             ) -> KeypointDetector:  # fmt: skip
        """The model file ``model_path`` in an onnxruntime session, with its ``card``."""
        import onnxruntime as ort

        try:
            session = ort.InferenceSession(str(model_path), providers=list(providers))
        except Exception as exc:  # onnxruntime raises its own exception types for a broken file
            raise DetectorError(f"{model_path}: onnxruntime cannot load it ({exc})") from None
        return cls(session, card, str(model_path))

    def reset(self) -> None:
        """Nothing to forget: each image is detected on its own (the :class:`Detector` call)."""

    # ---- images in ------------------------------------------------------------------------

    def _fit(self, size: tuple[int, int]) -> _Fit:
        (w, h), (W, H) = size, self.card.input_size
        if not self.card.letterbox:
            return _Fit(W / w, H / h, 0.0, 0.0)
        s = min(W / w, H / h)
        return _Fit(s, s, (W - round(w * s)) / 2.0, (H - round(h * s)) / 2.0)

    def _prepare(self, image, fit: _Fit) -> np.ndarray:
        card = self.card
        W, H = card.input_size
        w, h = round(image.shape[1] * fit.scale_x), round(image.shape[0] * fit.scale_y)
        if min(w, h) < 1:
            raise DetectorError(f"image {image.shape[1]}x{image.shape[0]} px shrinks to {w}x{h} at the network's "
                                f"{W}x{H} input: too elongated to detect on")  # fmt: skip
        canvas = np.zeros((H, W, 3), np.uint8)
        x0, y0 = int(fit.pad_x), int(fit.pad_y)
        canvas[y0 : y0 + h, x0 : x0 + w] = cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)
        if card.channel_order == "RGB":
            canvas = canvas[..., ::-1]
        x = (canvas.astype(np.float32) / 255.0 - np.float32(card.mean)) / np.float32(card.std)
        return x.transpose(2, 0, 1) if card.input_layout == "NCHW" else x

    @staticmethod
    def _check_image(image, index: int) -> np.ndarray:
        a = np.asarray(image)
        if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8 or min(a.shape[:2]) < 1:
            raise DetectorError(f"image {index}: expected an (H, W, 3) uint8 BGR array, got {a.dtype} {a.shape}")
        return a

    # ---- keypoints out --------------------------------------------------------------------

    def _maps(self, outputs: list[np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray | None]:
        """Score maps (n, K, H', W') and locref (n, 2K, H', W') channel first, checked."""
        K = len(self.card.bodyparts)
        tf = self.card.output_layout == "tensorflow"
        scores = outputs[0]
        locref = outputs[1] if len(outputs) > 1 else None
        if scores.ndim != 4 or scores.shape[0] != n or scores.shape[3 if tf else 1] != K:
            want = f"({n}, H', W', {K})" if tf else f"({n}, {K}, H', W')"
            raise DetectorError(f"{self.source}: output {self.card.scores_output!r} has shape {scores.shape}, "
                                f"the card says {want} ({self.card.output_layout} layout, {K} bodyparts)")  # fmt: skip
        if tf:
            scores = scores.transpose(0, 3, 1, 2)
            locref = None if locref is None else locref.transpose(0, 3, 1, 2)
        if locref is not None and locref.shape != (n, 2 * K, *scores.shape[2:]):
            raise DetectorError(f"{self.source}: output {self.card.locref_output!r} has {locref.shape} channels-first, "
                                f"expected {(n, 2 * K, *scores.shape[2:])}")  # fmt: skip
        return scores, locref

    def detect(self, images: Sequence[np.ndarray]) -> list[np.ndarray]:
        """Keypoints (6, 3) in raw pixels for each image; all images go through one inference
        call (two when the model's batch is fixed at one)."""
        images = [self._check_image(im, n) for n, im in enumerate(images)]
        fits = [self._fit((im.shape[1], im.shape[0])) for im in images]
        batch = np.stack([self._prepare(im, f) for im, f in zip(images, fits, strict=True)])
        if self._fixed_batch == 1 and len(images) > 1:
            runs = [self.session.run(self._outputs, {self._input: batch[j : j + 1]}) for j in range(len(images))]
            outputs = [np.concatenate([r[m] for r in runs]) for m in range(len(self._outputs))]
        else:
            outputs = self.session.run(self._outputs, {self._input: batch})
        scores, locref = self._maps(outputs, len(images))
        out = []
        for j, fit in enumerate(fits):
            parts = decode(scores[j], None if locref is None else locref[j], self.card.stride, self.card.locref_stdev)
            parts[:, 0] = (parts[:, 0] - fit.pad_x) / fit.scale_x
            parts[:, 1] = (parts[:, 1] - fit.pad_y) / fit.scale_y
            parts[:, 2] = np.clip(parts[:, 2], 0.0, 1.0)
            out.append(self._map.apply(parts))
        return out

    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Keypoints (6, 3) ``(u_px, v_px, likelihood)`` of one image, raw pixels."""
        return self.detect([image])[0]

    def stereo(self, left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both views of a frame in one call; the images must have the same size."""
        if np.shape(left)[:2] != np.shape(right)[:2]:
            raise DetectorError(f"left image {np.shape(left)[:2]} and right {np.shape(right)[:2]} differ in size")
        left_kp, right_kp = self.detect([left, right])
        return left_kp, right_kp
