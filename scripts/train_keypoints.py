"""Train the shipped keypoint model on rendered divers, export it to ONNX, write its card.

Usage: python scripts/train_keypoints.py [--out models/f2f_diver_small] [--steps 4000] [--seed 0]
Needs the training extra (PyTorch, CPU is enough): pip install '.[train]'. Reproducible: every
random draw (scenes, water, noise, weights, batches) comes from --seed. On this project's 2-core
machine the default run takes about 45 minutes (43 to train); see models/README.md.

Data: --train-pairs stereo pairs rendered by f2f_track.sim.render through the 640x480 example rig
(both views used), scaled to the network input (256x192, what the detector's letterbox does to a
640x480 image), horizontally flipped at random with the left/right keypoints swapped. Targets:
a Gaussian of sigma 1.5 cells at stride 4 for every visible keypoint, nothing for hidden ones,
so a hidden keypoint scores low. Network: a small encoder-decoder (strides 4-16, back to 4),
sigmoid score maps in DeepLabCut's PyTorch layout (B, 6, 48, 64); no location refinement: the
detector refines the peak by a quadratic fit.

Held-out evaluation (--val-pairs pairs from another seed): mean pixel error per keypoint on
visible keypoints in 640x480 pixels, PCK at 5 and 10 px, written into the card.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import cv2
import numpy as np
import torch
import yaml
from torch import nn

from f2f_track.detect import card_path, load_detector
from f2f_track.io import load_rig
from f2f_track.keypoints import KEYPOINTS, LEFT_HIP, LEFT_SHOULDER, RIGHT_HIP, RIGHT_SHOULDER
from f2f_track.sim.scenes import random_scene, render_scene

INPUT_W, INPUT_H, STRIDE, SIGMA_CELLS = 256, 192, 4, 1.5
MEAN, STD = (0.485, 0.456, 0.406), (0.229, 0.224, 0.225)  # RGB
FLIP = [0, 1, RIGHT_SHOULDER, LEFT_SHOULDER, RIGHT_HIP, LEFT_HIP]  # keypoint order after a mirror image
RIG = Path(__file__).resolve().parent.parent / "calib" / "paper_640x480.yaml"


def render_set(n_pairs: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Images (2n, H, W, 3) uint8 BGR at the network input, keypoints (2n, 6, 2) in input pixels,
    visibility (2n, 6)."""
    rig = load_rig(RIG)
    rng = np.random.default_rng(seed)
    scale = INPUT_W / rig.size[0]
    images, uv, vis = [], [], []
    for _ in range(n_pairs):
        r = render_scene(random_scene(rng, rig), rig, rng)
        for img, kp, v in ((r.left, r.uv_left, r.visible_left), (r.right, r.uv_right, r.visible_right)):
            images.append(cv2.resize(img, (INPUT_W, INPUT_H), interpolation=cv2.INTER_AREA))
            uv.append(kp * scale)
            vis.append(v & np.isfinite(kp).all(axis=1))
    return np.stack(images), np.nan_to_num(np.stack(uv), nan=-1e3), np.stack(vis)


def targets(uv: np.ndarray, vis: np.ndarray) -> np.ndarray:
    """Gaussian score maps (N, 6, H/4, W/4) centred where each visible keypoint's cell is."""
    hs, ws = INPUT_H // STRIDE, INPUT_W // STRIDE
    yy, xx = np.mgrid[0:hs, 0:ws]
    cx = (uv[..., 0] - STRIDE / 2) / STRIDE
    cy = (uv[..., 1] - STRIDE / 2) / STRIDE
    d2 = (xx[None, None] - cx[..., None, None]) ** 2 + (yy[None, None] - cy[..., None, None]) ** 2
    return (np.exp(-d2 / (2 * SIGMA_CELLS**2)) * vis[..., None, None]).astype(np.float32)


def block(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class HeatmapNet(nn.Module):
    """Strides 2, 4 (features), 8, 16 (context), back up to 4; six sigmoid score maps."""

    def __init__(self, k: int = len(KEYPOINTS)):
        super().__init__()
        self.s4 = nn.Sequential(block(3, 24, 2), block(24, 32, 2), block(32, 32))
        self.s8 = nn.Sequential(block(32, 64, 2), block(64, 64))
        self.s16 = nn.Sequential(block(64, 96, 2), block(96, 96), block(96, 96))
        self.up8 = block(96 + 64, 64)
        self.up4 = block(64 + 32, 48)
        self.head = nn.Conv2d(48, k, 1)

    def forward(self, x):
        f4 = self.s4(x)
        f8 = self.s8(f4)
        f16 = self.s16(f8)
        u8 = self.up8(torch.cat([nn.functional.interpolate(f16, scale_factor=2.0, mode="nearest"), f8], 1))
        u4 = self.up4(torch.cat([nn.functional.interpolate(u8, scale_factor=2.0, mode="nearest"), f4], 1))
        return torch.sigmoid(self.head(u4))


def to_input(images: np.ndarray) -> torch.Tensor:
    """BGR uint8 (N, H, W, 3) -> normalised RGB (N, 3, H, W), as the card tells the detector."""
    x = images[..., ::-1].astype(np.float32) / 255.0
    return torch.from_numpy(((x - np.float32(MEAN)) / np.float32(STD)).transpose(0, 3, 1, 2).copy())


def train(model, images, uv, vis, steps: int, batch: int, rng: np.random.Generator, log_every: int = 100) -> None:
    opt = torch.optim.AdamW(model.parameters(), lr=2e-3, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=2e-3, total_steps=steps, pct_start=0.1)
    t0 = time.time()
    for step in range(steps):
        idx = rng.integers(0, len(images), batch)
        imgs, kp, v = images[idx].copy(), uv[idx].copy(), vis[idx].copy()
        flip = rng.random(batch) < 0.5
        imgs[flip] = imgs[flip, :, ::-1]
        kp[flip, :, 0] = INPUT_W - 1 - kp[flip, :, 0]
        kp[flip], v[flip] = kp[flip][:, FLIP], v[flip][:, FLIP]
        y = torch.from_numpy(targets(kp, v))
        pred = model(to_input(imgs))
        weight = 1.0 + 20.0 * y  # the peaks are few pixels among many
        loss = (weight * nn.functional.binary_cross_entropy(pred, y, reduction="none")).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        if step % log_every == 0 or step == steps - 1:
            print(f"step {step:5d}/{steps} loss {loss.item():.4f} ({time.time() - t0:.0f} s)", flush=True)


def export(model, out: Path, metrics: dict) -> Path:
    model.eval()
    onnx_path = out.with_suffix(".onnx")
    torch.onnx.export(model, torch.zeros(1, 3, INPUT_H, INPUT_W), str(onnx_path), input_names=["image"],
                      output_names=["scores"], dynamic_axes={"image": {0: "B"}, "scores": {0: "B"}}, opset_version=17,
                      dynamo=False)  # fmt: skip
    card = {"name": out.stem, "input_size": [INPUT_W, INPUT_H], "input_layout": "NCHW", "channel_order": "RGB",
            "mean": list(MEAN), "std": list(STD), "output_layout": "pytorch", "stride": STRIDE,
            "bodyparts": list(KEYPOINTS), "scores_output": "scores", "letterbox": True, "pcutoff": 0.05,
            "description": metrics["description"]}  # fmt: skip
    card_path(onnx_path).write_text(yaml.safe_dump(card, sort_keys=False, width=100))
    return onnx_path


def evaluate(onnx_path: Path, n_pairs: int, seed: int) -> dict:
    """Held-out renders at full 640x480 through the detector as users run it."""
    rig = load_rig(RIG)
    det = load_detector(onnx_path)
    rng = np.random.default_rng(seed)
    errs, lik_hidden, lik_visible = [], [], []
    t_det = []
    for _ in range(n_pairs):
        r = render_scene(random_scene(rng, rig), rig, rng)
        t0 = time.perf_counter()
        left, right = det.stereo(r.left, r.right)
        t_det.append(time.perf_counter() - t0)
        for kp, uv, vis in ((left, r.uv_left, r.visible_left), (right, r.uv_right, r.visible_right)):
            e = np.linalg.norm(kp[:, :2] - uv, axis=1)
            errs.append(np.where(vis, e, np.nan))
            lik_visible += list(kp[vis, 2])
            lik_hidden += list(kp[~vis & np.isfinite(uv).all(axis=1), 2])
    E = np.array(errs)
    per_kp = {k: float(np.nanmean(E[:, j])) for j, k in enumerate(KEYPOINTS)}
    e = E[np.isfinite(E)]
    return {"val_pairs": n_pairs, "val_seed": seed, "mean_px": float(e.mean()), "median_px": float(np.median(e)),
            "mean_px_per_keypoint": per_kp, "pck_5px": float((e < 5).mean()), "pck_10px": float((e < 10).mean()),
            "median_likelihood_visible": float(np.median(lik_visible)),
            "median_likelihood_hidden": float(np.median(lik_hidden)) if lik_hidden else None,
            "stereo_pair_ms": float(np.median(t_det) * 1e3)}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("models/f2f_diver_small"))
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--batch", type=int, default=24)
    ap.add_argument("--train-pairs", type=int, default=4000)
    ap.add_argument("--val-pairs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    cv2.setNumThreads(args.threads)
    t0 = time.time()
    images, uv, vis = render_set(args.train_pairs, args.seed)
    print(f"rendered {len(images)} training images in {time.time() - t0:.0f} s", flush=True)
    model = HeatmapNet()
    print(f"{sum(p.numel() for p in model.parameters())} parameters", flush=True)
    train(model, images, uv, vis, args.steps, args.batch, np.random.default_rng(args.seed + 1))
    minutes = (time.time() - t0) / 60
    args.out.parent.mkdir(parents=True, exist_ok=True)
    onnx_path = export(model, args.out, {"description": "pending evaluation"})
    metrics = evaluate(onnx_path, args.val_pairs, args.seed + 1000)
    metrics.update(train_minutes=round(minutes, 1), steps=args.steps, train_images=len(images), seed=args.seed)
    description = (
        f"A small heatmap network ({sum(p.numel() for p in model.parameters())} parameters) trained by "
        f"scripts/train_keypoints.py (seed {args.seed}, {args.steps} steps, {len(images)} images, {minutes:.0f} min on "
        "2 CPU cores) ONLY on divers rendered by f2f_track.sim.render. On held-out renders (seed "
        f"{metrics['val_seed']}, 640x480): mean error {metrics['mean_px']:.1f} px on visible keypoints, "
        f"PCK@10px {metrics['pck_10px']:.2f}, {metrics['stereo_pair_ms']:.0f} ms per stereo pair on this CPU. "
        "Its accuracy on real divers is unknown: it has never seen one."
    )
    metrics["description"] = description
    export(model, args.out, metrics)
    out_json = args.out.with_suffix(".metrics.json")
    out_json.write_text(json.dumps(metrics, indent=1) + "\n")
    print(json.dumps(metrics, indent=1))


if __name__ == "__main__":
    main()
