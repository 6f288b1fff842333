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
from f2f_track.io.outputs import CommitOnSuccess

__all__ = ["BagPairs", "ResultBag", "rig_from_bag", "info_topic", "write_stereo_bag", "read_bag_messages"]


class BagPairs:
    """Iterate :class:`~f2f_track.io.images.StereoFrame` of a bag's two image topics.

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
        from f2f_track.io.images import StereoFrame

        reader = _open(self.path)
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
            yield StereoFrame(stamp / 1e9, left[stamp], right[int(best)], source, int(stamp))


def _open(path: Path):
    try:
        from rosbags.highlevel import AnyReader

        from f2f_track.ros.messages import typestore
    except ImportError:
        raise ImageError("reading bags needs the rosbags package: pip install 'f2f_track[bags]'") from None
    try:
        reader = AnyReader([path], default_typestore=typestore())
        reader.open()
    except Exception as exc:  # rosbags raises several reader errors for a bad bag
        raise ImageError(f"{path}: cannot open as a ROS bag ({exc})") from None
    return reader


def info_topic(image_topic: str) -> str:
    """The camera_info topic beside an image topic: ``/stereo/left/image_raw`` ->
    ``/stereo/left/camera_info`` (image_transport's convention)."""
    return image_topic.rsplit("/", 1)[0] + "/camera_info"


def rig_from_bag(path, left_info: str, right_info: str):
    """The rig of the first ``sensor_msgs/CameraInfo`` on each of the two topics
    (:func:`f2f_track.ros.rig_from_camera_info`). Raises ImageError for a missing topic,
    CalibrationError for an unusable calibration (naming the bag and topic)."""
    from f2f_track.ros.messages import rig_from_camera_info

    path = Path(path)
    reader = _open(path)
    try:
        msgs = []
        for topic in (left_info, right_info):
            conns = [c for c in reader.connections if c.topic == topic]
            if not conns:
                have = sorted({c.topic for c in reader.connections})
                raise ImageError(f"{path}: no camera_info topic {topic!r} (topics: {', '.join(have)}); give --rig")
            if not conns[0].msgtype.endswith("/CameraInfo"):
                raise ImageError(f"{path}: {topic} carries {conns[0].msgtype}, not sensor_msgs/CameraInfo")
            conn, _, raw = next(iter(reader.messages(connections=conns)))
            msgs.append(reader.deserialize(raw, conn.msgtype))
    finally:
        reader.close()
    return rig_from_camera_info(msgs[0], msgs[1], f"{path}:{left_info} + {right_info}")


class ResultBag(CommitOnSuccess):
    """The tracker's results as a rosbag2 (MCAP) folder, written whole or not at all: into a
    hidden folder beside ``path``, renamed onto it by :meth:`close` (an exception drops it).
    Topics under ``namespace`` (see :data:`f2f_track.ros.TOPICS`; ``/tf`` as is)."""

    def __init__(self, path, frames=None, namespace: str = "/f2f_track"):
        from rosbags.rosbag2 import StoragePlugin, Writer

        from f2f_track.io.outputs import check_bag_output
        from f2f_track.ros.messages import TOPICS, RosFrames, typestore

        self.path = Path(path)
        check_bag_output(self.path, force=True)  # never replaces a folder that is not a bag
        self.ts, self.frames = typestore(), frames or RosFrames()
        self._tmp = self.path.with_name(f".{self.path.name}.partial")
        if self._tmp.exists():
            import shutil

            shutil.rmtree(self._tmp)
        self._writer = Writer(self._tmp, version=8, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._conns = {name: self._writer.add_connection(name if name.startswith("/") else f"{namespace}/{name}",
                                                          msgtype, typestore=self.ts)
                       for name, msgtype in TOPICS.items()}  # fmt: skip
        self.counts = dict.fromkeys(TOPICS, 0)

    def write(self, t_ns: int, estimate, command) -> None:
        from f2f_track.ros.messages import result_messages

        for name, msg in result_messages(self.ts, t_ns, estimate, command, self.frames).items():
            self._writer.write(self._conns[name], int(t_ns), self.ts.serialize_cdr(msg, msg.__msgtype__))
            self.counts[name] += 1

    def close(self) -> None:
        import os
        import shutil

        self._writer.close()
        if self.path.exists():
            shutil.rmtree(self.path)
        os.replace(self._tmp, self.path)

    def abort(self) -> None:
        import shutil

        try:
            self._writer.close()
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)


def write_stereo_bag(path, frames, rig, namespace: str = "/stereo", frame_id: str = "camera_left_optical",
                     t0_ns: int = 1_700_000_000_000_000_000) -> int:  # fmt: skip
    """Write stereo frames as a rosbag2 (MCAP) the way a stereo driver records them:
    ``<namespace>/{left,right}/image_raw`` (``sensor_msgs/Image``, bgr8) and
    ``<namespace>/{left,right}/camera_info`` (:func:`f2f_track.ros.messages.camera_info_message`),
    stamped ``t0_ns + t_s``. For testing a pipeline or the node on a rendered dive. Written whole
    or not at all (a hidden folder renamed onto ``path``); returns the number of frames."""
    import os
    import shutil

    from rosbags.rosbag2 import StoragePlugin, Writer

    from f2f_track.io.outputs import check_bag_output
    from f2f_track.ros.messages import camera_info_message, typestore

    path = Path(path)
    check_bag_output(path, force=True)
    tmp = path.with_name(f".{path.name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    ts = typestore()
    Image, Header, Time = (ts.types[n] for n in ("sensor_msgs/msg/Image", "std_msgs/msg/Header",
                                                 "builtin_interfaces/msg/Time"))  # fmt: skip
    n = 0
    try:
        with Writer(tmp, version=8, storage_plugin=StoragePlugin.MCAP) as w:
            kinds = (("image_raw", Image.__msgtype__), ("camera_info", "sensor_msgs/msg/CameraInfo"))
            conns = {(v, k): w.add_connection(f"{namespace}/{v}/{k}", t, typestore=ts)
                     for v in ("left", "right") for k, t in kinds}  # fmt: skip
            for frame in frames:
                t_ns = t0_ns + int(round(frame.t_s * 1e9))
                head = Header(stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=frame_id)
                for view, img in (("left", frame.left), ("right", frame.right)):
                    data = np.ascontiguousarray(img).reshape(-1)
                    msg = Image(header=head, height=img.shape[0], width=img.shape[1], encoding="bgr8",
                                is_bigendian=0, step=img.shape[1] * 3, data=data)  # fmt: skip
                    w.write(conns[(view, "image_raw")], t_ns, ts.serialize_cdr(msg, Image.__msgtype__))
                    info = camera_info_message(ts, rig, view, head)
                    w.write(conns[(view, "camera_info")], t_ns, ts.serialize_cdr(info, info.__msgtype__))
                n += 1
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if path.exists():
        shutil.rmtree(path)
    os.replace(tmp, path)
    return n


def read_bag_messages(path) -> tuple[dict[str, str], dict[str, list]]:
    """Every message of a bag, deserialised with the standard types: ``(types, messages)``,
    ``types`` topic -> message type, ``messages`` topic -> ``[(t_ns, message), ...]`` in bag
    order. For reading a result bag back (tests, scripts); a robot reads topics, not this."""
    reader = _open(Path(path))
    try:
        types = {c.topic: c.msgtype for c in reader.connections}
        messages: dict[str, list] = {}
        for conn, t_ns, raw in reader.messages():
            messages.setdefault(conn.topic, []).append((t_ns, reader.deserialize(raw, conn.msgtype)))
    finally:
        reader.close()
    return types, messages
