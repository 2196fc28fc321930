import struct
from pathlib import Path

import numpy as np
import pytest

from policies.npst3.motion_loaders import (
    MotionFormatError,
    load_bvh,
    load_c3d,
    load_csv,
    load_log,
    load_motion,
    load_npy,
)
from tests.helpers import SHARED_DATA

TAKES = SHARED_DATA / "npst3-styles"


def test_log_format(tmp_path):
    path = tmp_path / "0-happy.log"
    path.write_text("name ts   x y z   roll pitch yaw  err delay\n"
                    "anonymous:0 100 500000000   0.1 0.2 0.3\n"
                    "anonymous:0 100 510000000   0.2 0.2 0.3\n"
                    "anonymous:0 101 0   0.3 0.2 0.3\n")
    motion = load_log(path)
    np.testing.assert_allclose(motion.times_s, [0.0, 0.01, 0.5])
    np.testing.assert_allclose(motion.positions_m[:, 0], [0.1, 0.2, 0.3])
    bad = tmp_path / "bad.log"
    bad.write_text("name ts x y z\nanonymous:0 1 2\n")
    with pytest.raises(MotionFormatError, match="bad.log:2"):
        load_log(bad)


@pytest.mark.skipif(not TAKES.is_dir(), reason=f"thesis style takes not present at {TAKES}")
def test_thesis_takes_load():
    for path in sorted(TAKES.glob("*.log")):
        motion = load_log(path)
        assert len(motion.times_s) > 1000 and np.all(np.diff(motion.times_s) > 0)


def test_csv_with_and_without_header(tmp_path):
    headed = tmp_path / "demo.csv"
    headed.write_text("time,x,y,z,extra\n0,1,2,3,9\n0.1,2,2,3,9\n0.25,3,2,3,9\n")
    motion = load_motion(headed, units="mm")
    np.testing.assert_allclose(motion.times_s, [0, 0.1, 0.25])
    np.testing.assert_allclose(motion.positions_m[0], [0.001, 0.002, 0.003])
    plain = tmp_path / "plain.csv"
    plain.write_text("1;2;3\n4;5;6\n")
    motion = load_csv(plain, rate_hz=20)
    np.testing.assert_allclose(motion.times_s, [0, 0.05])
    with pytest.raises(MotionFormatError, match="header needs"):
        (tmp_path / "h.csv").write_text("a,b,c\n1,2,3\n4,5,6\n")
        load_csv(tmp_path / "h.csv")


def test_npy(tmp_path):
    np.save(tmp_path / "m.npy", np.array([[0.0, 1, 2, 3], [0.5, 1, 2, 4]]))
    motion = load_npy(tmp_path / "m.npy")
    np.testing.assert_allclose(motion.times_s, [0, 0.5])
    np.save(tmp_path / "bad.npy", np.zeros((4, 5)))
    with pytest.raises(MotionFormatError, match="bad.npy"):
        load_npy(tmp_path / "bad.npy")


BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT RightHand
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.1
0 0 0 0 0 0 0 0 0
1 0 0 90 0 0 0 0 0
"""


def test_bvh_forward_kinematics(tmp_path):
    path = tmp_path / "take.bvh"
    path.write_text(BVH)
    motion = load_bvh(path)  # picks RightHand, BVH in cm
    np.testing.assert_allclose(motion.positions_m, [[0, 0.1, 0], [0.01 - 0.1, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(load_bvh(path, joint="RightHand_end").positions_m[1], [0.01 - 0.15, 0, 0], atol=1e-12)
    with pytest.raises(MotionFormatError, match="no joint"):
        load_bvh(path, joint="LeftFoot")


def _param(group: int, name: str, kind: int, shape: list[int], payload: bytes, last: bool = False) -> bytes:
    body = struct.pack("<bB", kind, len(shape)) + bytes(shape) + payload + b"\x00"
    offset = 0 if last else 2 + len(body)
    return struct.pack("<bb", len(name), group) + name.encode() + struct.pack("<h", offset) + body


def write_c3d(path: Path, points: np.ndarray, rate: float, labels: list[str]) -> None:
    """A minimal float-format C3D: header, one parameter block, point data."""
    frames, count, _ = points.shape
    header = bytearray(512)
    header[0], header[1] = 2, 0x50
    struct.pack_into("<HHHHH", header, 2, count, 0, 1, frames, 0)
    struct.pack_into("<fHHf", header, 12, -1.0, 3, 0, rate)
    width = max(len(label) for label in labels)
    group = struct.pack("<bb", 5, -1) + b"POINT" + struct.pack("<h", 3) + b"\x00"
    params = (group
              + _param(1, "LABELS", -1, [width, count], b"".join(l.ljust(width).encode() for l in labels))
              + _param(1, "UNITS", -1, [2], b"mm")
              + _param(1, "RATE", 4, [], struct.pack("<f", rate), last=True))
    block = bytearray(512)
    block[0:4] = bytes([1, 0x50, 1, 84])
    block[4:4 + len(params)] = params
    data = np.concatenate([points, np.zeros((frames, count, 1))], axis=2).astype("<f4")
    data[1, 1, 3] = -1.0  # marker 1 invalid in frame 1
    path.write_bytes(bytes(header) + bytes(block) + data.tobytes())


def test_c3d_reader(tmp_path):
    points = np.arange(4 * 2 * 3, dtype=float).reshape(4, 2, 3)
    path = tmp_path / "take.c3d"
    write_c3d(path, points, 100.0, ["LWRA", "RFIN"])
    first = load_c3d(path)
    np.testing.assert_allclose(first.positions_m, points[:, 0] / 1000.0)
    np.testing.assert_allclose(first.times_s, [0, 0.01, 0.02, 0.03], atol=1e-9)
    hand = load_motion(path, marker="rfin")
    assert len(hand.times_s) == 3  # the invalid frame is dropped
    np.testing.assert_allclose(hand.times_s, [0, 0.02, 0.03], atol=1e-9)
    with pytest.raises(MotionFormatError, match="no marker"):
        load_c3d(path, marker="HEAD")
    (tmp_path / "junk.c3d").write_bytes(b"\x00" * 600)
    with pytest.raises(MotionFormatError, match="not a C3D"):
        load_c3d(tmp_path / "junk.c3d")


def test_unknown_and_missing_files(tmp_path):
    with pytest.raises(MotionFormatError, match="no such"):
        load_motion(tmp_path / "none.csv")
    (tmp_path / "x.mov").write_text("")
    with pytest.raises(MotionFormatError, match="unsupported"):
        load_motion(tmp_path / "x.mov")


def test_c3d_parameter_pointing_backwards_is_refused_not_looped_on(tmp_path):
    points = np.arange(4 * 2 * 3, dtype=float).reshape(4, 2, 3)
    path = tmp_path / "crafted.c3d"
    write_c3d(path, points, 100.0, ["LWRA", "RFIN"])
    data = bytearray(path.read_bytes())
    group_offset = 512 + 4 + 2 + len("POINT")  # the POINT group's next-offset field
    struct.pack_into("<h", data, group_offset, -(2 + len("POINT")))  # back onto the group itself
    path.write_bytes(bytes(data))
    with pytest.raises(MotionFormatError, match="points backwards"):
        load_c3d(path)
