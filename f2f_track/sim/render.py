"""A procedural underwater diver renderer: stereo images with ground-truth keypoints.

A diver is drawn from capsules and flat parts in 3-D: head with mask and regulator, neck, a
torso of chest, abdomen and pelvis, arms, legs with fins, a tank on the back; body proportions
from ANSUR II (:func:`f2f_track.anthropometry.body_segments`, conditioned on the torso of the
keypoint shape), limb configurations from :data:`POSES`. Each view of a stereo rig is rendered
with the painter's algorithm (far parts first), which also gives a depth map; water is applied
per pixel as ``I = J exp(-beta d) + B (1 - exp(-beta d))`` (attenuation ``beta`` per colour
channel, red strongest, and the veiling light ``B``), with light from above, marine snow, blur
and sensor noise (:class:`Water`).

Ground truth: the six keypoints projected through the rig exactly (raw pixels), and their
visibility in each view: inside the image and not behind another part of the scene by more than
``occlusion_tol_m`` (the far shoulder of a side-on diver, a hip behind an arm, a keypoint behind
a :class:`~f2f_track.sim.scenarios.BoxOccluder`). This is for training and testing detectors on
renders; it is not a photorealistic model of real divers.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import cv2
import numpy as np

from f2f_track.anthropometry import body_segments, torso_length
from f2f_track.geometry.body import transform_points
from f2f_track.geometry.rig import StereoRig
from f2f_track.keypoints import LEFT_HIP, LEFT_SHOULDER, N_KEYPOINTS, NECK, NOSE_BRIDGE, RIGHT_HIP, RIGHT_SHOULDER
from f2f_track.sim.poses import axis_rotation

__all__ = ["POSES", "Water", "StereoRender", "render_stereo", "diver_parts"]

# limb directions in the body frame (x to the diver's right, y toward the hips, z out of the chest)
POSES: dict[str, dict[str, tuple[float, float, float]]] = {
    "relaxed": {"upper_arm": (0.35, 1.0, 0.25), "forearm": (0.1, 0.7, 0.7), "thigh": (0.1, 1.0, 0.15),
                "shank": (0.0, 1.0, -0.35), "foot": (0.0, 0.6, -0.8)},
    "swimming": {"upper_arm": (0.15, 1.0, 0.0), "forearm": (0.05, 1.0, 0.1), "thigh": (0.08, 1.0, 0.0),
                 "shank": (0.0, 1.0, -0.1), "foot": (0.0, 1.0, -0.2)},
    "kneeling": {"upper_arm": (0.3, 1.0, 0.3), "forearm": (0.0, 0.5, 0.9), "thigh": (0.12, 1.0, 0.2),
                 "shank": (0.0, 0.15, -1.0), "foot": (0.0, -0.2, -1.0)},
    "reaching": {"upper_arm": (0.2, 0.3, 1.0), "forearm": (0.1, 0.1, 1.0), "thigh": (0.1, 1.0, 0.1),
                 "shank": (0.0, 1.0, -0.3), "foot": (0.0, 0.7, -0.7)},
}  # fmt: skip

_WETSUIT, _TRIM, _TANK = (38, 32, 30), (150, 80, 20), (40, 170, 220)  # BGR, before the water
_FIN, _MASK, _SKIN = (120, 60, 20), (60, 55, 50), (120, 150, 190)


@dataclass(frozen=True)
class Water:
    """Water between the camera and the diver.

    ``attenuation_per_m`` (B, G, R), ``veiling_bgr`` the colour of distant water, ``light_from_above``
    how much brighter the top of the image is than the bottom (0..1), ``snow`` marine-snow
    particles per image, ``blur_px`` Gaussian blur sigma, ``noise`` sensor noise sigma (0..255).
    """

    attenuation_per_m: tuple[float, float, float] = (0.06, 0.05, 0.35)
    veiling_bgr: tuple[float, float, float] = (150.0, 120.0, 40.0)
    light_from_above: float = 0.4
    snow: int = 150
    blur_px: float = 0.8
    noise: float = 3.0

    @staticmethod
    def sample(rng: np.random.Generator) -> Water:
        """Clear to turbid, green to blue water, as a training set wants."""
        turbidity = rng.uniform(0.5, 2.5)
        green = rng.uniform(0.0, 1.0)
        return Water(
            attenuation_per_m=(0.06 * turbidity, (0.04 + 0.04 * green) * turbidity, rng.uniform(0.25, 0.5) * turbidity),
            veiling_bgr=(rng.uniform(110, 180), rng.uniform(90, 160) + 40 * green, rng.uniform(20, 70)),
            light_from_above=rng.uniform(0.1, 0.6), snow=int(rng.integers(0, 400)), blur_px=rng.uniform(0.3, 2.0),
            noise=rng.uniform(1.0, 6.0),
        )  # fmt: skip


@dataclass(frozen=True)
class _Capsule:
    a: np.ndarray  # (3,) body or camera frame, metres
    b: np.ndarray
    r: float
    bgr: tuple[float, float, float]


@dataclass(frozen=True)
class _Flat:
    corners: np.ndarray  # (n, 3)
    bgr: tuple[float, float, float]


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def diver_parts(shape_body: np.ndarray, pose: str = "relaxed", segments: dict | None = None,
                kick: float = 0.0) -> list:  # fmt: skip
    """The diver's parts in its body frame, from the keypoint shape (6, 3) and a pose name.

    ``segments`` defaults to the ANSUR II mean body for the shape's torso length; ``kick``
    (radians) swings the legs in opposite directions (a flutter kick).
    """
    if pose not in POSES:
        raise ValueError(f"unknown pose {pose!r}; expected one of {tuple(POSES)}")
    S = np.asarray(shape_body, dtype=np.float64)
    seg = segments or body_segments(torso_length(S))
    dirs = {k: _unit(v) for k, v in POSES[pose].items()}
    parts: list = []
    ls, rs, lh, rh, neck, nose = S[LEFT_SHOULDER], S[RIGHT_SHOULDER], S[LEFT_HIP], S[RIGHT_HIP], S[NECK], S[NOSE_BRIDGE]
    hip_mid, back = 0.5 * (lh + rh), np.array([0.0, 0.0, -1.0])
    chest_r, waist_r = seg["chest_depth_m"] / 2, seg["waist_depth_m"] / 2
    # tank behind the back, then the torso, so the painter puts the tank behind
    tank_r = 0.09
    tank_top = neck + back * (chest_r + tank_r) + np.array([0.0, 0.05, 0.0])
    parts.append(_Capsule(tank_top, tank_top + np.array([0.0, 0.55, 0.0]), tank_r, _TANK))
    parts.append(
        _Capsule(
            ls + np.array([chest_r * 0.6, 0.06, 0.0]), rs - np.array([chest_r * 0.6, -0.06, 0.0]), chest_r, _WETSUIT
        )
    )
    parts.append(
        _Capsule(
            neck + np.array([0.0, 0.12, 0.0]),
            hip_mid - np.array([0.0, 0.05, 0.0]),
            seg["waist_breadth_m"] / 2,
            _WETSUIT,
        )
    )
    parts.append(_Capsule(lh, rh, waist_r, _WETSUIT))
    parts.append(_Flat(np.array([ls, rs, rh, lh]) + np.array([0.0, 0.0, chest_r * 0.5]), _WETSUIT))
    head_c = nose + np.array([0.0, 0.01, -(seg["head_length_m"] / 2 - 0.015)])
    head_r = seg["head_breadth_m"] / 2 + 0.01  # a hood
    parts.append(_Capsule(neck, head_c, seg["neck_r_m"], _WETSUIT))
    parts.append(_Capsule(head_c, head_c, head_r, _WETSUIT))
    mask_c = nose + np.array([0.0, 0.0, 0.015])
    parts.append(
        _Flat(mask_c + np.array([[-0.07, -0.035, 0], [0.07, -0.035, 0], [0.06, 0.04, 0], [-0.06, 0.04, 0]]), _MASK)
    )
    mouth = nose + np.array([0.0, 0.075, 0.01])
    parts.append(_Capsule(mouth, mouth + np.array([0.04, 0.02, 0.05]), 0.022, _TRIM))
    for side, shoulder, hip in ((-1.0, ls, lh), (1.0, rs, rh)):
        mirror = np.array([side, 1.0, 1.0])
        elbow = shoulder + dirs["upper_arm"] * mirror * seg["upper_arm_m"]
        wrist = elbow + dirs["forearm"] * mirror * seg["forearm_m"]
        hand = wrist + dirs["forearm"] * mirror * seg["hand_m"] * 0.8
        parts += [_Capsule(shoulder, elbow, seg["upper_arm_r_m"], _WETSUIT),
                  _Capsule(elbow, wrist, seg["forearm_r_m"], _WETSUIT),
                  _Capsule(wrist, hand, 0.035, _SKIN)]  # fmt: skip
        swing = axis_rotation(0, side * kick)
        knee = hip + swing @ (dirs["thigh"] * mirror) * seg["thigh_m"]
        ankle = knee + swing @ (dirs["shank"] * mirror) * seg["shank_m"]
        foot = swing @ (dirs["foot"] * mirror)
        toe = ankle + foot * 0.62  # fin blade
        width = _unit(np.cross(foot, [0.0, 0.0, 1.0] if abs(foot[2]) < 0.9 else [0.0, 1.0, 0.0])) * 0.11
        fin = np.array([ankle - width * 0.5, ankle + width * 0.5, toe + width, toe - width])
        parts += [_Capsule(hip, knee, seg["thigh_r_m"], _WETSUIT), _Capsule(knee, ankle, seg["calf_r_m"], _WETSUIT),
                  _Flat(fin, _FIN)]  # fmt: skip
    return parts


def _box_parts(box, t_s: float) -> list:
    """A BoxOccluder at time t_s as a flat part in the left camera frame (or nothing)."""
    if box is None or not box.t0_s <= t_s <= box.t1_s:
        return []
    x_c = box.x0_m + (box.x1_m - box.x0_m) * (t_s - box.t0_s) / (box.t1_s - box.t0_s)
    w, h = box.width_m / 2, box.height_m / 2
    corners = np.array([[x_c - w, box.y_m - h], [x_c + w, box.y_m - h], [x_c + w, box.y_m + h], [x_c - w, box.y_m + h]])
    return [_Flat(np.column_stack([corners, np.full(4, box.depth_m)]), (60, 90, 110))]


@dataclass(frozen=True)
class StereoRender:
    """Both views (H, W, 3) uint8 BGR; keypoints ``uv_left``/``uv_right`` (6, 2) raw pixels
    (NaN behind the camera); ``visible_left``/``visible_right`` (6,); depth maps (H, W) metres
    along each camera's z (inf on water)."""

    left: np.ndarray
    right: np.ndarray
    uv_left: np.ndarray
    uv_right: np.ndarray
    visible_left: np.ndarray
    visible_right: np.ndarray
    depth_left: np.ndarray
    depth_right: np.ndarray


_SHIFT = 2  # sub-pixel bits of OpenCV's drawing


def _fixed(uv, origin) -> np.ndarray:
    """Pixels relative to ``origin`` in OpenCV's fixed point (``_SHIFT`` fractional bits)."""
    return np.round((np.asarray(uv) - origin) * 2**_SHIFT).astype(np.int32)


def _moved(part, R: np.ndarray, t: np.ndarray):
    """A part moved by ``x -> R x + t``."""
    if isinstance(part, _Capsule):
        return _Capsule(R @ part.a + t, R @ part.b + t, part.r, part.bgr)
    return _Flat(part.corners @ R.T + t, part.bgr)


def _draw(parts_cam: list, camera, size) -> tuple[np.ndarray, np.ndarray]:
    """Object radiance (H, W, 3) float and depth (H, W) by the painter's algorithm."""
    w, h = size
    img = np.zeros((h, w, 3), np.float32)  # object radiance, before the water
    depth = np.full((h, w), np.inf, np.float32)
    f = float(camera.K[0, 0])
    keyed = []
    for part in parts_cam:
        pts = np.array([part.a, part.b]) if isinstance(part, _Capsule) else part.corners
        if (pts[:, 2] < 0.1).any():
            continue  # behind or at the camera
        keyed.append((float(pts[:, 2].mean()), part, pts))
    for z, part, pts in sorted(keyed, key=lambda k: -k[0]):
        uv = camera.project(pts)
        if not np.isfinite(uv).all():
            continue
        if isinstance(part, _Capsule):
            radii = f * part.r / pts[:, 2]
            d = uv[1] - uv[0]
            n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-9)
            poly = np.array([uv[0] + n * radii[0], uv[1] + n * radii[1], uv[1] - n * radii[1], uv[0] - n * radii[0]])
            reach = float(radii.max())
        else:
            poly, radii, reach = uv, None, 0.0
        x0, y0 = np.floor(poly.min(axis=0) - reach).astype(int)
        x1, y1 = np.ceil(poly.max(axis=0) + reach).astype(int) + 1
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
        if x0 >= x1 or y0 >= y1:
            continue
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
        origin = np.array([x0, y0])
        cv2.fillConvexPoly(mask, _fixed(poly, origin), 255, cv2.LINE_8, _SHIFT)
        if radii is not None:
            for c, r in zip(uv, radii, strict=True):
                centre = tuple(int(v) for v in _fixed(c, origin))
                cv2.circle(mask, centre, int(round(r * 2**_SHIFT)), 255, -1, cv2.LINE_8, _SHIFT)
        rows, cols = np.nonzero(mask)
        if not rows.size:
            continue
        # light from above: the upper part of each part a little brighter
        shade = np.interp(rows, [rows.min(), rows.max() + 1], [1.25, 0.7]).astype(np.float32)
        img[rows + y0, cols + x0] = np.float32(part.bgr) * shade[:, None]
        depth[rows + y0, cols + x0] = z
    return img, depth


def _water(img: np.ndarray, depth: np.ndarray, water: Water, rng: np.random.Generator) -> np.ndarray:
    h, w = depth.shape
    beta = np.asarray(water.attenuation_per_m, np.float32)
    gradient = np.linspace(1.0 + water.light_from_above / 2, 1.0 - water.light_from_above / 2, h, dtype=np.float32)
    veil_rows = np.asarray(water.veiling_bgr, np.float32) * gradient[:, None]  # (h, 3): open water, lit from above
    out = np.repeat(veil_rows[:, None, :], w, axis=1)
    rows, cols = np.nonzero(np.isfinite(depth))
    veil = veil_rows[rows]
    trans = np.exp(-depth[rows, cols][:, None] * beta)
    out[rows, cols] = (img[rows, cols] * gradient[rows][:, None] - veil) * trans + veil  # J t + B (1 - t)
    for _ in range(water.snow):
        x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
        cv2.circle(out, (x, y), int(rng.integers(0, 2)), tuple(float(v) for v in veil_rows[y] * 1.4), -1)
    if water.blur_px > 0:
        out = cv2.GaussianBlur(out, (0, 0), water.blur_px)
    cv2.setRNGSeed(int(rng.integers(2**31)))  # OpenCV's generator, seeded from ours: 8x faster than numpy's
    noise = np.empty_like(out)
    cv2.randn(noise, 0.0, float(water.noise))
    out += noise
    return np.clip(out, 0, 255).astype(np.uint8)


def _visibility(uv: np.ndarray, P: np.ndarray, depth: np.ndarray, tol_m: float) -> np.ndarray:
    h, w = depth.shape
    vis = np.zeros(N_KEYPOINTS, bool)
    for k in range(N_KEYPOINTS):
        if not np.isfinite(uv[k]).all():
            continue
        u, v = int(round(uv[k, 0])), int(round(uv[k, 1]))
        if 0 <= u < w and 0 <= v < h:
            vis[k] = P[k, 2] <= depth[v, u] + tol_m
    return vis


def render_stereo(rig: StereoRig, body2cam: np.ndarray, shape_body: np.ndarray, rng: np.random.Generator,
                  pose: str = "relaxed", water: Water | None = None, segments: dict | None = None,
                  kick: float = 0.0, box=None, t_s: float = 0.0, occlusion_tol_m: float = 0.12
                  ) -> StereoRender:  # fmt: skip
    """Render both views of a diver at ``body2cam`` (4x4) with keypoint shape ``shape_body``.

    ``box`` is a :class:`~f2f_track.sim.scenarios.BoxOccluder` drawn at time ``t_s``.
    """
    water = water or Water()
    parts = diver_parts(shape_body, pose, segments, kick)
    T = np.asarray(body2cam, dtype=np.float64)
    parts_left = [_moved(p, T[:3, :3], T[:3, 3]) for p in parts] + _box_parts(box, t_s)
    parts_right = [_moved(p, rig.R, rig.T) for p in parts_left]
    P_left = transform_points(T, shape_body)
    P_right = P_left @ rig.R.T + rig.T
    out = {}
    for view, cam, cam_parts, P in (("left", rig.left, parts_left, P_left), ("right", rig.right, parts_right, P_right)):
        img, depth = _draw(cam_parts, cam, rig.size)
        uv = cam.project(P)
        uv[P[:, 2] <= 0] = np.nan
        out[view] = (_water(img, depth, water, rng), uv, _visibility(uv, P, depth, occlusion_tol_m), depth)
    (li, lu, lv, ld), (ri, ru, rv, rd) = out["left"], out["right"]
    return StereoRender(li, ri, lu, ru, lv, rv, ld, rd)


#: Conditions for a real photo seen through water (``f2f-track bench detector --water``):
#: ``(distance_m, Water, brightness)``; the photo's pixels all at that distance.
WATER_LOOKS = {
    "clear": None,
    "water_3m": (3.0, Water(snow=0, blur_px=0.0), 1.0),
    "turbid_3m": (3.0, Water(attenuation_per_m=(0.15, 0.2, 0.9), veiling_bgr=(120.0, 150.0, 60.0), snow=300,
                             blur_px=1.2, noise=4.0), 1.0),  # fmt: skip
    "dark": (2.0, Water(snow=0, blur_px=0.0, noise=6.0), 0.25),
}


def underwater_look(image: np.ndarray, look: str, seed: int = 0) -> np.ndarray:
    """A photo as the camera would see it through water (:data:`WATER_LOOKS`): every pixel
    attenuated and veiled as at the look's distance (the renderer's own water model), light
    from above, backscattered snow, blur, noise, the veiling light scaled by ``brightness``
    (low light)."""
    spec = WATER_LOOKS[look]
    if spec is None:
        return image
    distance_m, water, brightness = spec
    water = dataclasses.replace(water, veiling_bgr=tuple(v * brightness for v in water.veiling_bgr))
    img = image.astype(np.float32) * brightness
    depth = np.full(image.shape[:2], distance_m, np.float32)
    return _water(img, depth, water, np.random.default_rng(seed))
