"""Build step beyond pyproject.toml: the wheel carries the default models, the example rigs and
the demo's logs (the repository's models/, calib/, examples/data/) as package data under
f2f_track/_shipped/, so that an installed f2f-track needs no checkout (f2f_track/io/shipped.py)."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

SHIPPED = {"models": "models", "calib": "calib", "examples": "examples/data"}  # as f2f_track.io.shipped
SUFFIXES = (".onnx", ".yaml", ".json", ".jsonl", ".md", ".mediapipe", ".csv", ".txt")


class BuildPyWithShipped(build_py):
    def run(self):
        super().run()
        if self.editable_mode:  # an editable install reads the repository's folders
            return
        root = Path(__file__).resolve().parent
        for name, src in SHIPPED.items():
            for f in sorted((root / src).rglob("*")):
                if f.is_file() and (f.suffix in SUFFIXES or f.name.startswith("LICENSE")):
                    dst = Path(self.build_lib) / "f2f_track" / "_shipped" / name / f.relative_to(root / src)
                    dst.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(f, dst)


setup(cmdclass={"build_py": BuildPyWithShipped})
