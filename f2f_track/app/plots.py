"""PNG figures of a replay (matplotlib, imported here only; nothing in the core imports this).

- ``setpoints.png``: the image plane like the paper's figures: the true (or reference) setpoint,
  each method's setpoint and the detected keypoints, at a few frames of the log;
- ``error.png``: the summed setpoint error over time, one line per method (log scale);
- ``status.png``: each method's status over time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from f2f_track.errors import DependencyError
from f2f_track.io.outputs import atomic_path
from f2f_track.keypoints import KEYPOINTS

__all__ = ["replay_figures", "servo_figures"]

_COLOURS = {"tracker": "tab:blue", "tracker (batch)": "tab:purple", "kalman": "tab:orange", "per-frame": "tab:red"}
_STYLES = {"tracker (batch)": ":"}  # the batch solution dotted, so the causal tracker under it shows
_STATUS_COLOURS = {"initializing": "tab:gray", "tracking": "tab:green", "coasting": "gold", "lost": "tab:red",
                   "none": "lightgray"}  # fmt: skip
_SKELETON = [(0, 1), (2, 1), (1, 3), (2, 4), (3, 5), (4, 5)]  # nose-neck, shoulders-neck, shoulders-hips, hips


def require() -> None:
    """Raise :class:`~f2f_track.errors.DependencyError` unless matplotlib is installed (checked
    before a run that ends in figures, not after it)."""
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:
        raise DependencyError("the figures need matplotlib: pip install 'f2f_track[plots]', or ask for no plots "
                              "(--no-plots)")  # fmt: skip


def _pyplot():
    require()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=90, format=Path(path).suffix.lstrip(".") or "png")
    finally:
        plt.close(fig)
    return path


def _draw_body(ax, px, style, colour, label):
    px = np.asarray(px)
    for a, b in _SKELETON:
        ax.plot(px[[a, b], 0], px[[a, b], 1], style, color=colour, lw=1.2)
    ax.plot(px[:, 0], px[:, 1], "o", color=colour, ms=4, label=label)


def _setpoints(report, log, rig, path: Path, n_panels: int = 4) -> Path:
    plt = _pyplot()
    w, h = rig.size
    after = np.flatnonzero(log.t_s >= report.settle_s)
    frames = np.linspace(after[0] if after.size else 0, len(log) - 1, n_panels).astype(int)
    truth = log.true_setpoint_px(rig, report.standoff_m) if log.has_truth else None
    fig, axes = plt.subplots(1, n_panels, figsize=(4.2 * n_panels, 3.6), squeeze=False)
    for ax, j in zip(axes[0], frames, strict=True):
        ref = truth[j] if truth is not None else report.reference_px
        if ref is not None:
            _draw_body(ax, ref, "-", "black", report.against)
        for name, m in report.metrics.items():
            est = m.estimates[j] if m.estimates else None
            if est is not None:
                _draw_body(ax, est.setpoint_px, _STYLES.get(name, "--"), _COLOURS.get(name, "tab:gray"), f"{name} s*")
        seen = ~np.isnan(log.left[j, :, 0])
        ax.plot(log.left[j, seen, 0], log.left[j, seen, 1], "x", color="tab:green", ms=5, label="detections (left)")
        ax.set_xlim(0, w)
        ax.set_ylim(h, 0)
        ax.set_aspect("equal")
        ax.set_xlabel("u (px)", fontsize=8)
        ax.set_ylabel("v (px)", fontsize=8)
        ax.set_title(f"t = {log.t_s[j]:.1f} s", fontsize=9)
    axes[0][0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"setpoints in the left image (px), standoff {report.standoff_m} m; keypoints {', '.join(KEYPOINTS)}",
                 fontsize=9)  # fmt: skip
    return _save(plt, fig, path)


def _missing_spans(log, pcutoff: float = 0.05) -> list[tuple[float, float]]:
    """Time spans where either view reports fewer than all six keypoints (occlusions, dropouts)."""
    seen = lambda d: (np.nan_to_num(d[:, :, 2], nan=0.0) >= pcutoff).all(axis=1)  # noqa: E731
    short = ~(seen(log.left) & seen(log.right))
    dt = float(np.median(np.diff(log.t_s))) if len(log) > 1 else 0.1
    spans, start = [], None
    for j, flag in enumerate(short):
        if flag and start is None:
            start = log.t_s[j]
        if not flag and start is not None:
            spans.append((start, log.t_s[j]))
            start = None
    if start is not None:
        spans.append((start, log.t_s[-1] + dt))
    return spans


def _error(report, log, path: Path) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.8))
    for n, (a, b) in enumerate(_missing_spans(log)):
        ax.axvspan(a, b, color="0.9", lw=0, label="a keypoint not detected" if n == 0 else None)
    causal = report.metrics.get("tracker")
    for name, m in report.metrics.items():
        e = m.setpoint_err_px.copy()
        if name == "tracker (batch)" and causal is not None:  # only where the causal tracker had an estimate
            e[causal.status == "none"] = np.nan
        # markers: an isolated estimate between gaps has no line to draw
        ax.semilogy(m.t_s, e, _STYLES.get(name, "-"), lw=1, marker=".", ms=3, color=_COLOURS.get(name), label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("summed setpoint error (px)")
    ax.set_title(f"against the {report.against}", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save(plt, fig, path)


def _status(report, path: Path) -> Path:
    plt = _pyplot()
    names = list(report.metrics)
    fig, ax = plt.subplots(figsize=(9, 1.2 + 0.5 * len(names)))
    labelled: set[str] = set()
    for row, name in enumerate(names):
        m = report.metrics[name]
        edges = np.r_[m.t_s, m.t_s[-1] + (np.median(np.diff(m.t_s)) if m.t_s.size > 1 else 0.1)]
        for status, colour in _STATUS_COLOURS.items():
            sel = np.flatnonzero(m.status == status)
            if sel.size:
                spans = [(edges[j], edges[j + 1] - edges[j]) for j in sel]
                ax.broken_barh(
                    spans,
                    (row - 0.4, 0.8),
                    color=colour,
                    label=None if status in labelled else status.replace("none", "no estimate"),
                )
                labelled.add(status)
    ax.set_yticks(range(len(names)), names)
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=7, ncol=5, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    return _save(plt, fig, path)


def replay_figures(report, log, rig, out_dir, error: bool = True) -> list[Path]:
    """Write the figures into ``out_dir`` (``error.png`` only with ``error``: something to score
    against); returns their paths."""
    out = Path(out_dir)
    paths = [_setpoints(report, log, rig, out / "setpoints.png")]
    if error:
        paths.append(_error(report, log, out / "error.png"))
    return paths + [_status(report, out / "status.png")]


_SERVO_COLOURS = {"perfect": "black", "tracker": "tab:blue", "kalman": "tab:orange", "per-frame": "tab:red"}
#: The tracker runs once per camera-motion source: the same colour, told apart by the line.
_CAMERA_MOTION_LINES = {"none": "-", "odometry": "--", "commanded": ":"}


def servo_style(run) -> dict:
    """Line colour (by method) and style (by the camera motion the method was given) of a run."""
    return {"color": _SERVO_COLOURS.get(run.method), "ls": _CAMERA_MOTION_LINES.get(run.spec.camera_motion, "-.")}


def servo_figures(runs: dict, out_dir) -> list[Path]:
    """Figures of closed-loop runs (name -> :class:`~f2f_track.sim.servo.ServoRun`):
    ``trajectory.png`` (top-down x-z: each robot's camera path with its heading every 2 s, and
    the diver's centroid), ``servo_errors.png`` (distance to the standoff point, facing error,
    twist error against the perfect-perception twist) and ``servo_status.png``."""
    plt = _pyplot()
    out = Path(out_dir)
    paths = []
    fig, ax = plt.subplots(figsize=(6.5, 6))
    for name, run in runs.items():
        style = servo_style(run)
        c = style["color"]
        xz = run.cam2world[:, [0, 2], 3]
        ax.plot(xz[:, 0], xz[:, 1], **style, label=f"robot: {name}")
        step = max(int(2.0 / (run.t_s[1] - run.t_s[0])), 1)
        heading = run.cam2world[::step][:, [0, 2], 2]
        ax.quiver(xz[::step, 0], xz[::step, 1], heading[:, 0], heading[:, 1], color=c, scale=12, width=0.004)
    diver = next(iter(runs.values())).centroid_world
    ax.plot(diver[:, 0], diver[:, 2], color="tab:green", lw=3, label="diver (centroid)")
    ax.scatter(diver[0, 0], diver[0, 2], color="tab:green", marker="o")
    ax.set_xlabel("world x, m (right at the start)")
    ax.set_ylabel("world z, m (forward at the start)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.set_title("top-down: camera paths (arrows: optical axis every 2 s)")
    paths.append(_save(plt, fig, out / "trajectory.png"))
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for name, run in runs.items():
        style = servo_style(run)
        axes[0].plot(run.t_s, run.pos_err_m, **style, label=name)
        axes[1].plot(run.t_s, run.facing_err_deg, **style, label=name)
        d = run.twist - run.twist_perfect
        axes[2].plot(run.t_s, np.linalg.norm(d[:, :3], axis=1), **style, label=name)
    axes[0].axhline(0.3, color="gray", ls=":")
    axes[1].axhline(20.0, color="gray", ls=":")
    axes[0].set_ylabel("to standoff point, m")
    axes[1].set_ylabel("facing error, deg")
    axes[2].set_ylabel("|v - v_perfect|, m/s")
    axes[2].set_xlabel("time, s")
    axes[0].legend(fontsize=8)
    paths.append(_save(plt, fig, out / "servo_errors.png"))
    fig, ax = plt.subplots(figsize=(9, 0.6 + 0.5 * len(runs)))
    for row, run in enumerate(runs.values()):
        for status, colour in _STATUS_COLOURS.items():
            mask = run.status == status
            ax.scatter(run.t_s[mask], np.full(mask.sum(), row), color=colour, marker="|", s=80,
                       label=status if row == 0 else None)  # fmt: skip
    ax.set_yticks(range(len(runs)), list(runs))
    ax.set_xlabel("time, s")
    ax.legend(fontsize=7, ncol=5, loc="upper center", bbox_to_anchor=(0.5, 1.6))
    paths.append(_save(plt, fig, out / "servo_status.png"))
    return paths
