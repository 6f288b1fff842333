"""A filterpy baseline: constant-velocity Kalman filters on the triangulated keypoints.

What one writes in an afternoon, kept as an honest comparison for the factor-graph tracker: one
filter per keypoint on its 3-D position and velocity in the left camera frame, fed by stereo
triangulation (measurement noise from the stereo geometry), with a chi-square gate against
outliers; the published body frame and setpoint are computed from the six filtered points.
Same interface as the tracker: ``update(t_s, left, right) -> Estimate``.
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass

import numpy as np
from filterpy.kalman import KalmanFilter

from f2f_track.errors import GeometryError, KeypointError
from f2f_track.estimate import Estimate
from f2f_track.gate import FrameGate
from f2f_track.geometry.body import body_frame, check_standoff, invert_transform, transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.geometry.stereo import triangulate_checked
from f2f_track.ibvs.setpoint import setpoint
from f2f_track.keypoints import N_KEYPOINTS

__all__ = ["KalmanConfig", "KalmanBaseline"]

log = logging.getLogger(__name__)
_CHI2_3DOF_999 = 16.266  # 99.9 % quantile of chi-square with 3 degrees of freedom


@dataclass(frozen=True)
class KalmanConfig:
    """Settings of :class:`KalmanBaseline` (units in the names).

    Attributes
    ----------
    standoff_m : float
        Setpoint distance along the optical axis.
    pcutoff : float
        Likelihood cut-off of the detections.
    sigma_px : float
        Assumed detector noise per image axis, pixels; sets the triangulation covariance.
    accel_sigma_mps2 : float
        White-acceleration process noise of each keypoint, m/s^2.
    init_speed_sigma_mps : float
        Initial velocity uncertainty, m/s.
    lost_after_s : float
        Time without any accepted measurement after which the track is lost and restarted.
    gate_chi2 : float
        Measurements whose squared Mahalanobis distance exceeds this are rejected as outliers.
    """

    standoff_m: float = 2.0
    pcutoff: float = 0.05
    sigma_px: float = 10.0
    accel_sigma_mps2: float = 0.5
    init_speed_sigma_mps: float = 0.5
    lost_after_s: float = 2.0
    gate_chi2: float = _CHI2_3DOF_999


class KalmanBaseline:
    """Six constant-velocity Kalman filters feeding the published per-frame geometry.

    Parameters
    ----------
    rig : StereoRig
    config : KalmanConfig, optional
    **overrides
        Fields of :class:`KalmanConfig`, e.g. ``standoff_m=1.5``.

    Notes
    -----
    Status: ``initializing`` until every keypoint has been measured once; ``tracking`` when at
    least one keypoint was accepted this frame; ``coasting`` (prediction only) otherwise; ``lost``
    once nothing was accepted for ``lost_after_s``, after which the filters restart. Rejected
    frames (see :class:`~f2f_track.gate.FrameGate`) return None and are counted in
    ``gate.rejected``.
    """

    def __init__(self, rig: StereoRig, config: KalmanConfig | None = None, **overrides):
        self.rig = rig
        self.config = dataclasses.replace(config or KalmanConfig(), **overrides)
        check_standoff(self.config.standoff_m)
        self.gate = FrameGate()
        self.reset()

    def reset(self) -> None:
        """Forget the track (the frame gate's counts are kept)."""
        self.filters: list[KalmanFilter | None] = [None] * N_KEYPOINTS
        self.last_measured_s: float | None = None
        self.t_s: float | None = None
        self.gate.reset()

    def _measurement_cov(self, P: np.ndarray) -> np.ndarray:
        """Triangulation covariance of a point (left camera frame), from the stereo geometry."""
        rect = self.rig.rectification
        f, B, s = rect.f_px, rect.baseline_m, self.config.sigma_px
        X_rect = rect.R1 @ P
        Z = max(X_rect[2], 1e-3)  # the rectified depth: the one disparity measures
        sxy, sz = Z * s / f, Z * Z * s * np.sqrt(2.0) / (f * B)
        J = np.array([[1 / Z, 0, -X_rect[0] / Z**2], [0, 1 / Z, -X_rect[1] / Z**2], [0, 0, 1]])
        # rectified (x/z, y/z, z) have std (s/f, s/f, sz); map to XYZ by the inverse Jacobian
        Jinv = np.linalg.inv(J)
        C_rect = Jinv @ np.diag([(sxy / Z) ** 2, (sxy / Z) ** 2, sz**2]) @ Jinv.T
        return rect.R1.T @ C_rect @ rect.R1

    def _new_filter(self, P: np.ndarray, R: np.ndarray) -> KalmanFilter:
        kf = KalmanFilter(dim_x=6, dim_z=3)
        kf.x = np.concatenate([P, np.zeros(3)])
        kf.P = np.zeros((6, 6))
        kf.P[:3, :3] = R
        kf.P[3:, 3:] = np.eye(3) * self.config.init_speed_sigma_mps**2
        kf.H = np.hstack([np.eye(3), np.zeros((3, 3))])
        return kf

    def _predict(self, dt: float) -> None:
        F = np.eye(6)
        F[:3, 3:] = np.eye(3) * dt
        q = self.config.accel_sigma_mps2**2 * np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]])
        Q = np.kron(q, np.eye(3))
        for kf in self.filters:
            if kf is not None:
                kf.predict(F=F, Q=Q)

    def _correct(self, P_cam: np.ndarray, valid: np.ndarray) -> int:
        accepted = 0
        for k in np.flatnonzero(valid):
            R = self._measurement_cov(P_cam[k])
            kf = self.filters[k]
            if kf is None:
                self.filters[k] = self._new_filter(P_cam[k], R)
                accepted += 1
                continue
            innovation = P_cam[k] - kf.x[:3]
            S = kf.P[:3, :3] + R
            if innovation @ np.linalg.solve(S, innovation) > self.config.gate_chi2:
                continue
            kf.update(P_cam[k], R=R)
            accepted += 1
        return accepted

    def update(self, t_s, left, right) -> Estimate | None:
        """Take one stereo frame; return the estimate, or None if the frame is rejected.

        ``left``, ``right``: (6, 3) ``(u_px, v_px, likelihood)`` in raw pixels, as for
        :func:`~f2f_track.per_frame_setpoint`. Before every keypoint has been seen once there is
        no body frame: the estimate is None with status ``initializing`` logged at DEBUG.
        """
        frame = self.gate.check(t_s, left, right)
        if frame is None:
            return None
        if frame.restart:  # the clock jumped (FrameGate): start again
            self.reset()
            self.gate.last_t_s = frame.t_s
        if self.t_s is not None:
            self._predict(frame.t_s - self.t_s)
        self.t_s = frame.t_s
        pts = triangulate_checked(self.rig, frame.left, frame.right, self.config.pcutoff)
        if self._correct(pts.P_cam, pts.valid):
            self.last_measured_s = frame.t_s
            status = "tracking"
        elif self.last_measured_s is not None and frame.t_s - self.last_measured_s < self.config.lost_after_s:
            status = "coasting"
        else:
            status = "lost"
        if any(kf is None for kf in self.filters):
            log.debug(
                "t=%.3f s: initializing (%d of 6 keypoints seen)", frame.t_s, sum(kf is not None for kf in self.filters)
            )
            return None
        estimate = self._estimate(frame.t_s, status)
        if status == "lost":
            self.reset()
            self.gate.last_t_s = frame.t_s
        return estimate

    def _estimate(self, t_s: float, status: str) -> Estimate | None:
        P = np.array([kf.x[:3] for kf in self.filters])
        try:
            body2cam = body_frame(P)
        except KeypointError as exc:
            log.debug("t=%.3f s: no estimate (%s)", t_s, exc)
            return None
        shape = transform_points(invert_transform(body2cam), P)
        try:
            sp = setpoint(shape, self.rig.left, self.config.standoff_m)
        except GeometryError as exc:
            log.debug("t=%.3f s: no estimate (%s)", t_s, exc)
            return None
        return Estimate(
            t_s=t_s, status=status, body2cam=body2cam, shape_body=shape, setpoint_px=sp.px,
            setpoint_norm=sp.norm, setpoint_depth_m=sp.depth_m, features_px=self.rig.left.project(P),
            depth_m=P[:, 2], covariance=None,
        )  # fmt: skip
