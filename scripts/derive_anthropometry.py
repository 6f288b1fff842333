"""Derive the torso-segment statistics f2f_track uses from the ANSUR II public data.

Usage: python scripts/derive_anthropometry.py PATH/TO/ansur2 [-o f2f_track/data/anthropometry.json]

Reads ANSUR_II_MALE_Public.csv and ANSUR_II_FEMALE_Public.csv (Gordon et al. 2014, NATICK/
TR-15/007; public domain) and writes means, standard deviations, covariances and correlations
of the torso segments and their ratios, for women, men and both pooled. The CSV files are not
part of the project.

Segments (metres), all from standing measurements:
  shoulder_width_m  = biacromialbreadth (acromion to acromion)
  hip_width_m       = bicristalbreadth (iliac crest to iliac crest)
  torso_length_m    = suprasternaleheight - trochanterionheight (neck base to hip level)
  head_height_m     = stature - (sittingheight - eyeheightsitting) - suprasternaleheight
                      (neck base to eye level: the vertex-to-eye distance is taken sitting)
  shoulder_rise_m   = acromialheight - suprasternaleheight (shoulders above the neck base)

Body segments for the image renderer ("body" block; with torso_length_m first, so a body can be
drawn conditioned on its torso):
  upper_arm_m = acromionradialelength      forearm_m = radialestylionlength
  hand_m      = handlength                 thigh_m   = trochanterionheight - kneeheightmidpatella
  shank_m     = kneeheightmidpatella - lateralmalleolusheight
  foot_m      = footlength                 head_breadth_m, head_length_m = headbreadth, headlength
  chest_depth_m = chestdepth               waist_breadth_m, waist_depth_m = waistbreadth, waistdepth
  neck_r_m, upper_arm_r_m, forearm_r_m, thigh_r_m, calf_r_m = circumference / (2 pi) of the neck
  (base), flexed biceps, flexed forearm, thigh and calf
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

SEGMENTS = ("shoulder_width_m", "hip_width_m", "torso_length_m", "head_height_m", "shoulder_rise_m")
RATIOS = ("shoulder_width_m", "hip_width_m", "head_height_m")  # each divided by torso_length_m
COLUMNS = ("biacromialbreadth", "bicristalbreadth", "suprasternaleheight", "trochanterionheight",
           "stature", "sittingheight", "eyeheightsitting", "acromialheight")  # fmt: skip
BODY = ("torso_length_m", "upper_arm_m", "forearm_m", "hand_m", "thigh_m", "shank_m", "foot_m", "head_breadth_m",
        "head_length_m", "chest_depth_m", "waist_breadth_m", "waist_depth_m", "neck_r_m", "upper_arm_r_m",
        "forearm_r_m", "thigh_r_m", "calf_r_m")  # fmt: skip
CITATION = ("Gordon, C. C., et al. (2014). 2012 Anthropometric Survey of U.S. Army Personnel: Methods "
            "and Summary Statistics. Technical Report NATICK/TR-15/007, U.S. Army Natick Soldier "
            "Research, Development and Engineering Center. Public-release data (ANSUR II).")  # fmt: skip


def read_segments(path: Path) -> np.ndarray:
    """Rows of SEGMENTS in metres, one per subject."""
    with path.open(newline="", encoding="latin-1") as fh:
        rows = list(csv.DictReader(fh))
    mm = {c: np.array([float(r[c]) for r in rows]) for c in COLUMNS}
    seg = np.column_stack([
        mm["biacromialbreadth"],
        mm["bicristalbreadth"],
        mm["suprasternaleheight"] - mm["trochanterionheight"],
        mm["stature"] - (mm["sittingheight"] - mm["eyeheightsitting"]) - mm["suprasternaleheight"],
        mm["acromialheight"] - mm["suprasternaleheight"],
    ])  # fmt: skip
    return seg / 1000.0


def read_body(path: Path) -> np.ndarray:
    """Rows of BODY in metres, one per subject."""
    with path.open(newline="", encoding="latin-1") as fh:
        rows = list(csv.DictReader(fh))
    mm = {c: np.array([float(r[c]) for r in rows]) for c in rows[0] if c.islower() and _numeric(rows[0][c])}
    circle = lambda c: mm[c] / (2 * np.pi)  # noqa: E731
    body = np.column_stack([
        mm["suprasternaleheight"] - mm["trochanterionheight"], mm["acromionradialelength"], mm["radialestylionlength"],
        mm["handlength"], mm["trochanterionheight"] - mm["kneeheightmidpatella"],
        mm["kneeheightmidpatella"] - mm["lateralmalleolusheight"], mm["footlength"], mm["headbreadth"],
        mm["headlength"], mm["chestdepth"], mm["waistbreadth"], mm["waistdepth"], circle("neckcircumferencebase"),
        circle("bicepscircumferenceflexed"), circle("forearmcircumferenceflexed"), circle("thighcircumference"),
        circle("calfcircumference"),
    ])  # fmt: skip
    return body / 1000.0


def _numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def body_summary(body: np.ndarray) -> dict:
    return {"mean": body.mean(axis=0).round(5).tolist(), "cov": np.cov(body.T).round(8).tolist()}


def summary(seg: np.ndarray) -> dict:
    ratios = seg[:, [SEGMENTS.index(r) for r in RATIOS]] / seg[:, [SEGMENTS.index("torso_length_m")]]
    pct = lambda a, q: np.percentile(a, q, axis=0).round(5).tolist()  # noqa: E731
    return {
        "n": int(seg.shape[0]),
        "segments": {
            "mean": seg.mean(axis=0).round(5).tolist(),
            "std": seg.std(axis=0, ddof=1).round(5).tolist(),
            "p5": pct(seg, 5),
            "p95": pct(seg, 95),
            "cov": np.cov(seg.T).round(8).tolist(),
            "corr": np.corrcoef(seg.T).round(4).tolist(),
        },
        "ratios_to_torso_length": {
            "mean": ratios.mean(axis=0).round(5).tolist(),
            "std": ratios.std(axis=0, ddof=1).round(5).tolist(),
            "corr": np.corrcoef(ratios.T).round(4).tolist(),
        },
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ansur_dir", type=Path, help="folder with the ANSUR II public CSV files")
    ap.add_argument("-o", "--out", type=Path, default=Path("f2f_track/data/anthropometry.json"))
    args = ap.parse_args()
    female = read_segments(args.ansur_dir / "ANSUR_II_FEMALE_Public.csv")
    male = read_segments(args.ansur_dir / "ANSUR_II_MALE_Public.csv")
    bodies = {g: read_body(args.ansur_dir / f"ANSUR_II_{g.upper()}_Public.csv") for g in ("female", "male")}
    doc = {
        "source": CITATION,
        "derived_by": "scripts/derive_anthropometry.py",
        "segments": list(SEGMENTS),
        "ratios": [f"{r}/torso_length_m" for r in RATIOS],
        "female": summary(female),
        "male": summary(male),
        "pooled": summary(np.vstack([female, male])),
        "body_segments": list(BODY),
        "body": {
            **{g: body_summary(b) for g, b in bodies.items()},
            "pooled": body_summary(np.vstack(list(bodies.values()))),
        },  # fmt: skip
    }
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    for group in ("female", "male", "pooled"):
        s = doc[group]
        print(group, s["n"], dict(zip(SEGMENTS, s["segments"]["mean"], strict=True)),
              dict(zip(doc["ratios"], s["ratios_to_torso_length"]["std"], strict=True)))  # fmt: skip


if __name__ == "__main__":
    main()
