import re
import struct
import subprocess
import sys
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
from tests.helpers import REPO, SHARED_DATA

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


C3dParameter = tuple[int, list[int], bytes]  # type code (-1 char, 2 int16, 4 float32), dimensions, payload


def _c3d_text(value: str) -> C3dParameter:
    return -1, [len(value)], value.encode()


def _c3d_float(value: float) -> C3dParameter:
    return 4, [], struct.pack("<f", value)


def _c3d_array(code: str, *values: float) -> C3dParameter:
    return {"h": 2, "f": 4}[code], [len(values)], struct.pack(f"<{len(values)}{code}", *values)


def write_c3d(path: Path, points: np.ndarray, rate: float, labels: list[str],
              params: dict[str, C3dParameter | None] | None = None) -> None:
    """A minimal float-format C3D: header, one parameter block, point data. ``params`` replaces,
    adds (after the others) or, given None, leaves out POINT parameters."""
    frames, count, _ = points.shape
    header = bytearray(512)
    header[0], header[1] = 2, 0x50
    struct.pack_into("<HHHHH", header, 2, count, 0, 1, frames, 0)
    struct.pack_into("<fHHf", header, 12, -1.0, 3, 0, rate)
    width = max(len(label) for label in labels)
    group = struct.pack("<bb", 5, -1) + b"POINT" + struct.pack("<h", 3) + b"\x00"
    entries: dict[str, C3dParameter | None] = {
        "LABELS": (-1, [width, len(labels)], b"".join(l.ljust(width).encode() for l in labels)),
        "UNITS": (-1, [2], b"mm"),
        "RATE": (4, [], struct.pack("<f", rate))}
    entries.update(params or {})
    chain = [(name, entry) for name, entry in entries.items() if entry is not None]
    params_section = group + b"".join(_param(1, name, *entry, last=k == len(chain) - 1)
                                      for k, (name, entry) in enumerate(chain))
    block = bytearray(512)
    block[0:4] = bytes([1, 0x50, 1, 84])
    block[4:4 + len(params_section)] = params_section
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


def _c3d_take(tmp_path: Path, params: dict[str, C3dParameter | None], labels: list[str] | None = None) -> Path:
    path = tmp_path / "crafted.c3d"
    write_c3d(path, np.arange(4 * 2 * 3, dtype=float).reshape(4, 2, 3), 100.0, labels or ["LWRA", "RFIN"], params)
    return path


def _raises_naming(path: Path, expected: str, load) -> None:
    """``load()`` raises MotionFormatError whose message starts with the file and says ``expected``."""
    with pytest.raises(MotionFormatError, match=re.escape(expected)) as caught:
        load()
    assert str(caught.value).startswith(f"{path}:")


CRAFTED_POINT_PARAMETERS = [
    ("SCALE", _c3d_text("oops"), "the parameter POINT:SCALE should be one finite number, got the text 'oops'"),
    ("SCALE", _c3d_float(0.0), "POINT:SCALE is 0"),
    ("RATE", _c3d_array("f", 100, 200, 300), "the parameter POINT:RATE should be one finite number, got an array of 3 values"),
    ("RATE", _c3d_float(float("nan")), "the parameter POINT:RATE should be one finite number, got nan"),
    ("RATE", _c3d_float(-100.0), "POINT:RATE must be positive, got -100.0"),
    ("RATE", None, None),  # the header's rate, below made NaN
    ("DATA_START", _c3d_text("3"), "the parameter POINT:DATA_START should be one finite number, got the text '3'"),
    ("DATA_START", _c3d_array("h", 3, 3), "the parameter POINT:DATA_START should be one finite number, got an array of 2 values"),
    ("DATA_START", _c3d_float(2.5), "POINT:DATA_START must be a block number after the header, got 2.5"),
    ("DATA_START", _c3d_array("h", 0), "POINT:DATA_START must be a block number after the header, got 0"),
    ("UNITS", _c3d_float(1.0), "the parameter POINT:UNITS should be text, got 1.0"),
    ("LABELS", _c3d_array("h", 1, 2), "the parameter POINT:LABELS should be text, got an array of 2 values"),
]


@pytest.mark.parametrize("name, value, expected", CRAFTED_POINT_PARAMETERS,
                         ids=[f"{name}-{k}" for k, (name, _, _) in enumerate(CRAFTED_POINT_PARAMETERS)])
def test_c3d_point_parameter_of_the_wrong_type_or_value_is_refused(tmp_path, name, value, expected):
    path = _c3d_take(tmp_path, {name: value})
    if value is None:
        data = bytearray(path.read_bytes())
        struct.pack_into("<f", data, 20, float("nan"))  # the header's frame rate
        path.write_bytes(bytes(data))
        expected = "the header's POINT:RATE should be one finite number, got nan"
    _raises_naming(path, expected, lambda: load_c3d(path, marker="RFIN"))


def test_c3d_one_element_array_counts_as_a_scalar(tmp_path):
    path = _c3d_take(tmp_path, {"RATE": _c3d_array("f", 50.0), "UNITS": (-1, [2, 1], b"cm")})
    motion = load_c3d(path)
    np.testing.assert_allclose(motion.times_s, [0, 0.02, 0.04, 0.06], atol=1e-9)
    np.testing.assert_allclose(motion.positions_m[1], [0.06, 0.07, 0.08])  # frame 1 of marker 0, in cm


def test_c3d_zero_width_text_array_reads_as_empty_texts(tmp_path):
    path = _c3d_take(tmp_path, {"DESCRIPTIONS": (-1, [0, 2], b"")})
    assert len(load_c3d(path).times_s) == 4


@pytest.mark.parametrize("params, labels, expected", [
    ({"EXTRA": (3, [], b"\x00\x00\x00")}, None, "parameter 'EXTRA' has unknown type 3"),
    ({"EXTRA": (4, [255, 255], b"")}, None, "parameter 'EXTRA' runs past the end of the file"),
    ({}, ["LWRA", "RFIN", "HEAD"], "marker 'HEAD' is label 2 of POINT:LABELS, but the file has only 2 points"),
], ids=["unknown type", "past the end", "label past the points"])
def test_c3d_malformed_parameter_section_is_refused(tmp_path, params, labels, expected):
    path = _c3d_take(tmp_path, params, labels)
    _raises_naming(path, expected, lambda: load_c3d(path, marker="HEAD"))


def test_c3d_parameter_block_outside_the_file_is_refused(tmp_path):
    path = _c3d_take(tmp_path, {})
    data = bytearray(path.read_bytes())
    data[0] = 200  # the header's pointer to the parameter section
    path.write_bytes(bytes(data))
    _raises_naming(path, "not a C3D file (parameter block 200 is not within its", lambda: load_c3d(path))


def _npz_under_npy_name(path: Path) -> None:
    with path.open("wb") as handle:
        np.savez(handle, positions=np.zeros((4, 3)))


CRAFTED_FILES = [
    ("binary.log", b"\xff\xfe\x00\x01 not text\n", "not a text file"),
    ("huge.log", "name ts x y z\na 1 " + "9" * 400 + " 0.1 0.2 0.3\na 2 0 0.1 0.2 0.3\n", "huge.log:2: not a number"),
    ("nan.log", "name ts x y z\na 1 0 nan 0.2 0.3\na 2 0 0.1 0.2 0.3\n", "sample 0 is not a finite number"),
    ("binary.csv", b"\xff\xfe\x00\x01\n", "not a text file"),
    ("short.csv", "t,x,y,z\n1,2\n3,4\n", "the header puts column 'z' at position 4, but the rows have 2 values"),
    ("ragged.csv", "1,2,3\n4,5\n", "ragged.csv:2: 2 values, the first row has 3"),
    ("word.csv", "1,2,3\n4,five,6\n", "word.csv:2: not a number in '4,five,6'"),
    ("inf.csv", "1,2,3\n4,1e999,6\n", "sample 1 is not a finite number"),
    ("archive.npy", _npz_under_npy_name, "an .npz archive, not one array"),
    ("text.npy", lambda path: np.save(path, np.array([["a", "b", "c"]] * 2)), "expected an array of numbers, got dtype <U1"),
    ("empty.npy", lambda path: np.save(path, np.zeros((0, 3))), "needs at least two samples, got 0"),
    ("nothing.npy", b"", "No data left in file"),
    ("binary.bvh", b"\xff\xfe\x00\x01\n", "not a text file"),
    ("channel.bvh", BVH.replace("Xposition", "Wposition"), "unknown channel 'Wposition'"),
    ("static.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n}\nMOTION\nFrames: -1\nFrame Time: 0.1\n",
     "the skeleton has no channels"),
    ("frozen.bvh", BVH.replace("Frame Time: 0.1", "Frame Time: 0"), "Frame Time must be a positive number of seconds"),
    ("token.bvh", BVH.replace("OFFSET 0 10 0", "OFSET 0 10 0"), "unexpected token 'OFSET' in HIERARCHY"),
]


@pytest.mark.parametrize("name, write, expected", CRAFTED_FILES, ids=[name for name, _, _ in CRAFTED_FILES])
def test_crafted_text_and_array_files_are_refused_with_a_clear_error(tmp_path, name, write, expected):
    path = tmp_path / name
    if isinstance(write, bytes):
        path.write_bytes(write)
    elif isinstance(write, str):
        path.write_text(write)
    else:
        write(path)
    with pytest.raises(MotionFormatError, match=re.escape(expected)) as caught:
        load_motion(path)
    assert str(caught.value).count(str(path)) == 1  # named once, not once per wrapping


def test_csv_rate_must_be_positive(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("1,2,3\n4,5,6\n")
    _raises_naming(path, "rate_hz must be a positive number, got 0", lambda: load_csv(path, rate_hz=0))


def test_bvh_negative_channel_count_is_refused_not_looped_on(tmp_path):
    path = tmp_path / "backwards.bvh"
    path.write_text(BVH.replace("CHANNELS 3", "CHANNELS -2"))
    # In a child process, so that a parser stepping backwards fails the test rather than hanging it.
    child = subprocess.run([sys.executable, "-c", "import sys; from policies.npst3.motion_loaders import load_bvh; "
                            "load_bvh(sys.argv[1])", str(path)], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert f"MotionFormatError: {path}: negative channel count -2" in child.stderr
