"""Settings of the tracker, grouped by component; every field checked at construction.

Pose sigmas and covariances are in GTSAM's Pose3 tangent order: rotation first, then translation.
Units are in every name. ``TrackerConfig.with_overrides(sigma_px=2.0, lag_s=1.0)`` takes the
fields by their names (each unique across the groups), which is what ``Tracker(rig, **overrides)``
and the command line use; the groups are plain frozen dataclasses for anything else.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from f2f_track.geometry.body import check_standoff
from f2f_track.geometry.stereo import MAX_EPIPOLAR_RAD
from f2f_track.tracker.mirror import MirrorThresholds

__all__ = [
    "NoiseConfig",
    "SmootherConfig",
    "MotionConfig",
    "ShapeConfig",
    "GatingConfig",
    "LifecycleConfig",
    "MirrorConfig",
    "IBVSConfig",
    "TrackerConfig",
    "MOTION_MODELS",
    "ROBUST_KERNELS",
    "ANCHORS",
    "GROUPS",
]

MOTION_MODELS = ("constant_velocity", "random_walk")
ROBUST_KERNELS = ("cauchy", "huber", "none")
ANCHORS = ("centroid", "nose_bridge")
GROUPS = ("female", "male", "pooled")
INTERACTIONS = ("current", "desired", "mean")


def _numbers(obj, names, zero_ok: bool) -> None:
    """Each named field a finite number above 0 (or at least 0 with ``zero_ok``); booleans refused."""
    for name in names:
        value = getattr(obj, name)
        number = not isinstance(value, bool) and isinstance(value, int | float) and math.isfinite(value)
        if not (number and (value >= 0 if zero_ok else value > 0)):
            raise ValueError(f"{name} must be a {'non-negative' if zero_ok else 'positive'} number, got {value!r}")


def _positive(obj, *names: str) -> None:
    _numbers(obj, names, zero_ok=False)


def _non_negative(obj, *names: str) -> None:
    _numbers(obj, names, zero_ok=True)


def _choice(obj, name: str, choices: tuple) -> None:
    value = getattr(obj, name)
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")


@dataclass(frozen=True)
class NoiseConfig:
    """The detector's noise. ``sigma_px``: per image axis at likelihood 1, raw pixels of the rig;
    a detection's sigma is ``sigma_px / likelihood**likelihood_power``; ``pcutoff``: detections
    with a lower likelihood are not used; ``robust_kernel`` with width ``robust_k`` sigmas."""

    sigma_px: float = 10.0
    likelihood_power: float = 0.5
    pcutoff: float = 0.05
    robust_kernel: str = "cauchy"
    robust_k: float = 3.0

    def __post_init__(self):
        _positive(self, "sigma_px", "robust_k")
        _non_negative(self, "likelihood_power")
        if not (isinstance(self.pcutoff, int | float) and 0.0 < self.pcutoff <= 1.0):
            raise ValueError(f"pcutoff must be in (0, 1], got {self.pcutoff!r}")
        _choice(self, "robust_kernel", ROBUST_KERNELS)


@dataclass(frozen=True)
class SmootherConfig:
    """The fixed-lag smoother: every frame stays ``lag_s`` in the window; frames leave, and the
    window is relinearised (variables whose update exceeds ``relinearize_threshold``), on the
    first update of each ``block_s`` block. ``covariance``: the 6x6 covariance of ``body2cam``
    every update; ``keep_history``: every factor kept, for :meth:`Tracker.smooth`."""

    lag_s: float = 1.5
    block_s: float = 0.5
    relinearize_threshold: float = 0.01
    covariance: bool = True
    keep_history: bool = False

    def __post_init__(self):
        _positive(self, "lag_s", "block_s", "relinearize_threshold")


@dataclass(frozen=True)
class MotionConfig:
    """The diver's motion relative to the camera.

    ``motion_model``: ``"constant_velocity"`` (white-noise acceleration on three consecutive
    poses) or ``"random_walk"``. ``body_*_accel_*``: the relative motion's acceleration density,
    about and along the body axes (a hovering robot's sway included); ``diver_*_accel_*``: the
    diver's own, used where the camera's motion is known over both intervals.
    ``init_*_speed_*``: spread of the relative velocity over a track's first interval.
    ``adapt_accel_max`` (1: off, the default): every 15 frames the accelerations of the motion
    prior are scaled to ``adapt_accel_gain`` times what the latest 30 second-difference factors
    show (the root of their chi-square per degree of freedom, times the scale in use), halfway
    each time, held between 1 and ``adapt_accel_max``: real bodies move faster than the
    configured prior (docs/model.md, "An acceleration prior that follows the data").
    ``body_*_sigma_*_per_sqrt_s``: the random walk's diffusion. ``diver_speed_m_per_s``,
    ``diver_rate_rad_per_s``: where the camera's motion is known, the spread of the diver's own
    motion per frame. ``max_camera_*``: a camera motion faster than this is refused.
    """

    motion_model: str = "constant_velocity"
    adapt_accel_max: float = 1.0
    adapt_accel_gain: float = 3.0
    body_rot_accel_rad_per_s2: float = 0.5
    body_trans_accel_m_per_s2: float = 0.3
    diver_rot_accel_rad_per_s2: float = 0.25
    diver_trans_accel_m_per_s2: float = 0.15
    init_rot_speed_rad_per_s: float = 0.5
    init_trans_speed_m_per_s: float = 0.5
    body_rot_sigma_rad_per_sqrt_s: float = 0.6
    body_trans_sigma_m_per_sqrt_s: float = 0.4
    diver_speed_m_per_s: float = 1.0
    diver_rate_rad_per_s: float = 1.0
    max_camera_speed_m_per_s: float = 3.0
    max_camera_rate_rad_per_s: float = 3.0

    def __post_init__(self):
        _choice(self, "motion_model", MOTION_MODELS)
        _positive(self, *(f.name for f in dataclasses.fields(self) if f.name != "motion_model"))
        if not self.adapt_accel_max >= 1.0:
            raise ValueError(f"adapt_accel_max must be >= 1 (1: off), got {self.adapt_accel_max!r}")


@dataclass(frozen=True)
class ShapeConfig:
    """The body shape: a new set of torso variables every ``shape_epoch_s``, linked by random
    walks (``torso_drift_m_per_sqrt_s``); the nose bridge a per-frame random walk
    (``head_drift_m_per_sqrt_s``); ANSUR II ratio priors of ``anthropometry_group`` with their
    spreads times ``ratio_spread``, Gaussian or with the tails of ``ratio_kernel`` (beyond one
    spread); ``shape_prior_sigma_m`` on the initial (mean) shape, ``learned_shape_sigma_m`` on a
    learned one at re-acquisition; ``torso_scale_sigma``: torso length / latent scale;
    ``torso_prior_spread``: a weak Huber prior on the absolute torso length (the survey's mean,
    this many of its standard deviations; 0: none); ``symmetry_sigma_rad`` and
    ``symmetry_sigma_m``: every epoch's torso bilaterally symmetric, the shoulder and hip lines
    parallel within the angle and the neck on their bisector planes within the distance (0 for
    both: no symmetry factor). docs/experiments.md, "Shape priors", gives the evidence."""

    shape_epoch_s: float = 2.0
    torso_drift_m_per_sqrt_s: float = 0.003
    head_drift_m_per_sqrt_s: float = 0.01
    ratio_spread: float = 1.0
    ratio_kernel: str = "none"
    anthropometry_group: str = "pooled"
    shape_prior_sigma_m: float = 0.3
    learned_shape_sigma_m: float = 0.02
    torso_scale_sigma: float = 0.01
    torso_prior_spread: float = 1.5
    symmetry_sigma_rad: float = 0.1
    symmetry_sigma_m: float = 0.02

    def __post_init__(self):
        _positive(self, "shape_epoch_s", "torso_drift_m_per_sqrt_s", "head_drift_m_per_sqrt_s", "ratio_spread",
                  "shape_prior_sigma_m", "learned_shape_sigma_m", "torso_scale_sigma")  # fmt: skip
        _non_negative(self, "torso_prior_spread", "symmetry_sigma_rad", "symmetry_sigma_m")
        if (self.symmetry_sigma_rad == 0) != (self.symmetry_sigma_m == 0):
            raise ValueError("symmetry_sigma_rad and symmetry_sigma_m must both be positive or both 0, got "
                             f"{self.symmetry_sigma_rad!r}, {self.symmetry_sigma_m!r}")  # fmt: skip
        _choice(self, "anthropometry_group", GROUPS)
        _choice(self, "ratio_kernel", ROBUST_KERNELS)

    @property
    def symmetric(self) -> bool:
        return self.symmetry_sigma_rad > 0


@dataclass(frozen=True)
class GatingConfig:
    """Association: a detection farther than ``gate_rad + gate_growth_rad_per_s * (time since
    the last measurement)`` from its prediction is dropped (angles, turned into pixels with the
    left camera's focal length); a swapped left/right pair is taken when its cost is below
    ``swap_ratio`` of the given one; stereo pairs further apart than ``max_epipolar_rad``
    (rectified rows) enter as two monocular measurements."""

    gate_rad: float = 60.0 / 464.0
    gate_growth_rad_per_s: float = 200.0 / 464.0
    swap_ratio: float = 0.5
    max_epipolar_rad: float = MAX_EPIPOLAR_RAD

    def __post_init__(self):
        _positive(self, "gate_rad", "max_epipolar_rad")
        _non_negative(self, "gate_growth_rad_per_s")
        if not (isinstance(self.swap_ratio, int | float) and 0.0 < self.swap_ratio <= 1.0):
            raise ValueError(f"swap_ratio must be in (0, 1], got {self.swap_ratio!r}")


@dataclass(frozen=True)
class LifecycleConfig:
    """(Re)initialisation and loss: frames with ``min_init_points`` triangulated keypoints are
    buffered for ``init_window_s`` and solved in one batch (``init_iterations``); status
    ``initializing`` for ``initializing_s`` after; ``lost`` after ``lost_after_s`` without
    measurements. The clock (:class:`~f2f_track.gate.FrameGate`): frames closer than
    ``min_frame_interval_s`` to the last are skipped, a jump beyond ``max_time_jump_s`` (or back)
    that the next frame confirms restarts the track (``stats["clock_restarts"]``)."""

    min_init_points: int = 4
    initializing_s: float = 0.3
    init_window_s: float = 0.6
    init_iterations: int = 30
    lost_after_s: float = 2.0
    min_frame_interval_s: float = 0.002
    max_time_jump_s: float = 60.0

    def __post_init__(self):
        if not isinstance(self.min_init_points, int) or not 3 <= self.min_init_points <= 6:
            raise ValueError(f"min_init_points must be an integer from 3 to 6, got {self.min_init_points!r}")
        if not isinstance(self.init_iterations, int) or self.init_iterations < 1:
            raise ValueError(f"init_iterations must be a positive integer, got {self.init_iterations!r}")
        _positive(self, "init_window_s", "lost_after_s", "max_time_jump_s")
        _non_negative(self, "initializing_s", "min_frame_interval_s")
        if self.min_frame_interval_s >= self.max_time_jump_s:
            raise ValueError(f"min_frame_interval_s must be below max_time_jump_s, got {self.min_frame_interval_s}, "
                             f"{self.max_time_jump_s}")  # fmt: skip


@dataclass(frozen=True)
class MirrorConfig(MirrorThresholds):
    """The mirror test (:mod:`f2f_track.tracker.mirror`): the log-likelihood ratio of the estimated turn
    over its mirror, forgotten over ``tau_s``, held within ``+-bound``; ``ambiguous`` below
    ``ambiguous_below`` while the body is turned more than ``min_deviation_rad`` from facing; a
    re-initialisation below ``flip_below`` (:class:`~f2f_track.tracker.mirror.MirrorThresholds`); scored
    every ``every`` frames; each turn's pose fitted to the frame first in ``refit_iterations``
    Gauss-Newton steps held to it within ``refit_sigma_rad``, ``refit_sigma_m``
    (:func:`~f2f_track.tracker.mirror.mirror_evidence`)."""

    every: int = 3
    refit_iterations: int = 3
    refit_sigma_rad: float = 0.15
    refit_sigma_m: float = 0.1

    def __post_init__(self):
        _positive(self, "tau_s", "bound", "refit_sigma_rad", "refit_sigma_m")
        _non_negative(self, "min_deviation_rad", "full_bound_deviation_rad")
        if not self.flip_below < self.ambiguous_below <= self.bound:
            raise ValueError(f"need flip_below < ambiguous_below <= bound, got {self.flip_below}, "
                             f"{self.ambiguous_below}, {self.bound}")  # fmt: skip
        if isinstance(self.every, bool) or not isinstance(self.every, int) or self.every < 1:
            raise ValueError(f"every must be a positive integer, got {self.every!r}")
        n = self.refit_iterations
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f"refit_iterations must be a non-negative integer, got {self.refit_iterations!r}")


@dataclass(frozen=True)
class IBVSConfig:
    """The setpoint and :meth:`Tracker.ibvs`: ``standoff_m`` along the optical axis of the
    ``anchor``; lambda ``ibvs_gain`` (1/s); which interaction matrix; the actuated axes
    (vx, vy, vz, wx, wy, wz); the twist scaled by ``(ibvs_damp_sigma_rad / sigma)^2`` where the
    orientation's largest standard deviation exceeds it (0: never)."""

    standoff_m: float = 2.0
    anchor: str = "centroid"
    ibvs_gain: float = 0.5
    ibvs_interaction: str = "mean"
    ibvs_dof: tuple[bool, ...] = (True,) * 6
    ibvs_damp_sigma_rad: float = math.radians(10.0)

    def __post_init__(self):
        check_standoff(self.standoff_m)
        _choice(self, "anchor", ANCHORS)
        _choice(self, "ibvs_interaction", INTERACTIONS)
        _positive(self, "ibvs_gain")
        _non_negative(self, "ibvs_damp_sigma_rad")
        dof = self.ibvs_dof
        if not (isinstance(dof, tuple | list) and len(dof) == 6 and all(isinstance(d, bool) for d in dof)
                and any(dof)):  # fmt: skip
            raise ValueError(f"ibvs_dof must be six booleans (vx, vy, vz, wx, wy, wz), at least one True, got {dof!r}")
        object.__setattr__(self, "ibvs_dof", tuple(dof))


_GROUPS = {
    "noise": NoiseConfig,
    "smoother": SmootherConfig,
    "motion": MotionConfig,
    "shape": ShapeConfig,
    "gating": GatingConfig,
    "lifecycle": LifecycleConfig,
    "mirror": MirrorConfig,
    "ibvs": IBVSConfig,
}
#: flat override name -> (group, field); the mirror's fields are prefixed ``mirror_``
_FLAT = {
    (f"mirror_{f.name}" if group == "mirror" else f.name): (group, f.name)
    for group, cls in _GROUPS.items()
    for f in dataclasses.fields(cls)
}


@dataclass(frozen=True)
class TrackerConfig:
    """All settings of :class:`~f2f_track.Tracker`, one group per component."""

    noise: NoiseConfig = field(default_factory=NoiseConfig)
    smoother: SmootherConfig = field(default_factory=SmootherConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    shape: ShapeConfig = field(default_factory=ShapeConfig)
    gating: GatingConfig = field(default_factory=GatingConfig)
    lifecycle: LifecycleConfig = field(default_factory=LifecycleConfig)
    mirror: MirrorConfig = field(default_factory=MirrorConfig)
    ibvs: IBVSConfig = field(default_factory=IBVSConfig)

    def __post_init__(self):
        for name, cls in _GROUPS.items():
            if not isinstance(getattr(self, name), cls):
                raise TypeError(f"{name} must be a {cls.__name__}, got {type(getattr(self, name)).__name__}")

    @classmethod
    def fields(cls) -> tuple[str, ...]:
        """The names :meth:`with_overrides` takes."""
        return tuple(_FLAT)

    def with_overrides(self, **overrides) -> TrackerConfig:
        """A copy with fields replaced by their flat names (``sigma_px=2.0``,
        ``mirror_tau_s=5.0``); an unknown name is a TypeError, a bad value a ValueError."""
        by_group: dict[str, dict] = {}
        for name, value in overrides.items():
            if name not in _FLAT:
                raise TypeError(f"unknown tracker setting {name!r}; known: {', '.join(sorted(_FLAT))}")
            group, field_name = _FLAT[name]
            by_group.setdefault(group, {})[field_name] = value
        groups = {g: dataclasses.replace(getattr(self, g), **kw) for g, kw in by_group.items()}
        return dataclasses.replace(self, **groups)

    @classmethod
    def create(cls, **overrides) -> TrackerConfig:
        """``TrackerConfig().with_overrides(**overrides)``."""
        return cls().with_overrides(**overrides)
