"""YAML data files on the safe loader with limits: an alias bomb, deep nesting, a huge file and
Python tags are refused quickly, as the package's errors naming the file; ordinary anchors load.
"""

import time

import pytest
import yaml

from f2f_track import CalibrationError
from f2f_track.errors import DetectorError, LogFormatError
from f2f_track.io import load_rig
from f2f_track.io.deeplabcut import parse_bodypart_map
from f2f_track.io.safe_yaml import MAX_YAML_BYTES, load_yaml


def _bomb(levels: int) -> str:
    rows = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    rows += [f"{chr(98 + i)}: &{chr(98 + i)} [" + ",".join([f"*{chr(97 + i)}"] * 9) + "]" for i in range(levels)]
    return "\n".join(rows) + "\n"


def test_anchors_and_aliases_in_moderation_load():
    assert load_yaml("a: &x [1, 2]\nb: *x\n") == {"a": [1, 2], "b": [1, 2]}
    assert load_yaml(_bomb(4)) is not None  # 9^5 = 59,049 nodes expanded: allowed


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (_bomb(8), "alias bomb"),
        ("[" * 100 + "]" * 100, "nested deeper than 32"),
        ("a: " + "x" * (MAX_YAML_BYTES + 1), "characters, more than"),
        ("a: !!python/object/apply:os.system ['true']", "could not determine a constructor"),
    ],
)
def test_hostile_yaml_is_refused_fast(text, match):
    t0 = time.perf_counter()
    with pytest.raises(yaml.YAMLError, match=match):
        load_yaml(text)
    assert time.perf_counter() - t0 < 1.0


def test_each_reader_names_the_file(tmp_path):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("image_width: 640\n" + _bomb(8))
    t0 = time.perf_counter()
    with pytest.raises(CalibrationError, match=r"bomb.yaml.*alias bomb"):
        load_rig(bomb)
    assert time.perf_counter() - t0 < 1.0
    with pytest.raises(LogFormatError, match=r"bomb.yaml: cannot read the bodypart map .*alias bomb"):
        parse_bodypart_map(str(bomb))
    model = tmp_path / "m.onnx"
    model.write_bytes(b"\0")
    (tmp_path / "m.yaml").write_text(_bomb(8))
    from f2f_track.detect import card_path, load_detector

    card_path(model).write_text(_bomb(8))
    with pytest.raises(DetectorError, match=r"alias bomb"):
        load_detector(model)
