"""The ROS 2 package is consistent without ROS: its parameters file sets exactly the node's
declared parameters, the launch file starts the executable setup.py installs, package.xml
names the message packages the node imports."""

from __future__ import annotations

import ast
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

PKG = Path(__file__).resolve().parent.parent / "ros2" / "f2f_track_ros"


def _declared() -> dict:
    tree = ast.parse((PKG / "f2f_track_ros" / "node.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Tuple) and node.elts and all(isinstance(e, ast.Tuple) and len(e.elts) == 2
                                                             for e in node.elts):  # fmt: skip
            names = [e.elts[0].value for e in node.elts if isinstance(e.elts[0], ast.Constant)]
            if "left_image_topic" in names:
                return {e.elts[0].value: e.elts[1] for e in node.elts}
    raise AssertionError("no parameter declarations found")


def test_the_parameters_file_sets_the_declared_parameters():
    params = yaml.safe_load((PKG / "config" / "f2f_track.yaml").read_text())["f2f_track"]["ros__parameters"]
    assert set(params) == set(_declared())
    assert len(params["cam2vehicle"]) == 16


def test_launch_and_entry_point_agree_and_dependencies_are_declared():
    setup = (PKG / "setup.py").read_text()
    exe = re.search(r'"(\w+) = \{package_name\}\.node:main"', setup).group(1)
    assert f'executable="{exe}"' in (PKG / "launch" / "f2f_track.launch.py").read_text()
    deps = {e.text for e in ET.parse(PKG / "package.xml").getroot() if e.tag.endswith("depend")}
    imported = {m.group(1) for m in re.finditer(r"^from (\w+)(?:\.msg)? import", (PKG / "f2f_track_ros" / "node.py")
                                                .read_text(), re.M)} - {"__future__", "f2f_track", "numpy"}  # fmt: skip
    assert imported <= deps, imported - deps
