"""Stereo image pairs from ROS bags: ROS 1 ``.bag`` and rosbag2 folders (sqlite3 or MCAP).

Read without ROS by the ``rosbags`` package (``pip install 'f2f_track[bags]'``, imported when a
bag is opened). ``sensor_msgs/Image`` and ``sensor_msgs/CompressedImage`` topics; left and right
are paired by ``header.stamp`` (not by receive time), within ``max_skew_s``; a left image without
a partner is skipped and counted in :attr:`BagPairs.unpaired`, never silently. Frame times are
the left stamps in seconds (ROS time).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from f2f_track.errors import ImageError

__all__ = ["BagPairs"]


class BagPairs:
    """Iterate :class:`~f2f_track.image_replay.StereoFrame` of a bag's two image topics.

    Parameters
    ----------
    path : path
        A ROS 1 ``.bag`` file or a rosbag2 folder.
    left_topic, right_topic : str
    max_skew_s : float
        Largest stamp difference of a pair.

    Raises
    ------
    ImageError
        The bag cannot be opened, a topic is missing or is not an image topic, or a message
        cannot be decoded (naming the topic and stamp).
    """

    def __init__(self, path, left_topic: str, right_topic: str, max_skew_s: float = 0.005):
        self.path, self.topics, self.max_skew_s = Path(path), (left_topic, right_topic), max_skew_s
        self.unpaired = 0

    def _images(self, reader, topic: str) -> dict[int, np.ndarray]:
        from rosbags.image import message_to_cvimage

        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            have = sorted({c.topic for c in reader.connections})
            raise ImageError(f"{self.path}: no topic {topic!r} (topics: {', '.join(have)})")
        if not all(c.msgtype.endswith(("/Image", "/CompressedImage")) for c in conns):
            raise ImageError(f"{self.path}: {topic} carries {conns[0].msgtype}, not images")
        out = {}
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            stamp = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
            try:
                img = message_to_cvimage(msg, "bgr8")
            except Exception as exc:  # rosbags-image raises its own error types per encoding
                raise ImageError(f"{self.path}: {topic} at stamp {stamp} ns: cannot decode ({exc})") from None
            out[stamp] = np.ascontiguousarray(img)
        return out

    def __iter__(self) -> Iterator:
        from f2f_track.image_replay import StereoFrame

        try:
            from rosbags.highlevel import AnyReader
            from rosbags.typesys import Stores, get_typestore
        except ImportError:
            raise ImageError("reading bags needs the rosbags package: pip install 'f2f_track[bags]'") from None
        try:
            reader = AnyReader([self.path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
            reader.open()
        except Exception as exc:  # rosbags raises several reader errors for a bad bag
            raise ImageError(f"{self.path}: cannot open as a ROS bag ({exc})") from None
        try:
            left, right = (self._images(reader, t) for t in self.topics)
        finally:
            reader.close()
        stamps_r = np.array(sorted(right), dtype=np.int64)
        self.unpaired = 0
        for stamp in sorted(left):
            j = int(np.searchsorted(stamps_r, stamp))
            near = stamps_r[max(j - 1, 0) : j + 1]
            best = min(near, key=lambda s: abs(int(s) - stamp)) if near.size else None
            if best is None or abs(int(best) - stamp) > self.max_skew_s * 1e9:
                self.unpaired += 1
                continue
            source = (f"{self.path}:{self.topics[0]}@{stamp}", f"{self.path}:{self.topics[1]}@{int(best)}")
            yield StereoFrame(stamp / 1e9, left[stamp], right[int(best)], source)
