"""Readers of recorded hand motion: the thesis' ``.log`` takes, CSV/NPY positions, BVH and C3D.

Every reader returns a :class:`Motion`: timestamps in seconds and positions in metres, one 3D point
per sample. Resampling and windowing happen later (``trajectories``), on these timestamps.
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class MotionFormatError(ValueError):
    """A motion file could not be read; the message names the file."""


@dataclass(frozen=True)
class Motion:
    times_s: np.ndarray  # (T,)
    positions_m: np.ndarray  # (T, 3)
    source: str = ""

    def __post_init__(self) -> None:
        if self.times_s.ndim != 1 or self.positions_m.shape != (len(self.times_s), 3):
            raise MotionFormatError(f"{self.source}: expected (T,) times and (T, 3) positions, "
                                    f"got {self.times_s.shape} and {self.positions_m.shape}")
        if len(self.times_s) < 2:
            raise MotionFormatError(f"{self.source}: needs at least two samples, got {len(self.times_s)}")
        # NaN or infinite samples (a 'nan' in a CSV, an overflowing float) would poison the resampler.
        finite = np.isfinite(self.times_s) & np.isfinite(self.positions_m).all(axis=1)
        if not finite.all():
            raise MotionFormatError(f"{self.source}: sample {int(np.argmin(finite))} is not a finite number")


_UNIT_TO_M = {"m": 1.0, "cm": 0.01, "mm": 0.001}


def _unit_factor(units: str, path: Path) -> float:
    try:
        return _UNIT_TO_M[units.strip().lower()]
    except KeyError:
        raise MotionFormatError(f"{path}: unknown length unit {units!r} (use m, cm or mm)") from None


def _excerpt(line: str) -> str:
    """A line quoted for an error message, cut short (a crafted line can be megabytes)."""
    line = line.strip()
    return repr(line if len(line) <= 60 else line[:60] + "...")


def _read_text(path: Path) -> str:
    try:
        return path.read_text()
    except UnicodeDecodeError as error:
        raise MotionFormatError(f"{path}: not a text file (undecodable byte at offset {error.start})") from None


# ----------------------------------------------------------------------------- thesis .log takes
def load_log(path: str | Path) -> Motion:
    """A Vicon take: header line, then ``name seconds nanoseconds x y z ...`` (metres), whitespace separated."""
    path = Path(path)
    times, points = [], []
    for number, line in enumerate(_read_text(path).split("\n"), start=1):
        fields = line.split()
        if number == 1 and fields and not _is_number(fields[1] if len(fields) > 1 else ""):
            continue  # the header line
        if not fields:
            continue
        if len(fields) < 6:
            raise MotionFormatError(f"{path}:{number}: expected 'name sec nsec x y z', got {_excerpt(line)}")
        try:
            times.append(int(fields[1]) + int(fields[2]) * 1e-9)
            points.append([float(v) for v in fields[3:6]])
        except (ValueError, OverflowError):  # OverflowError: an integer too large for a float
            raise MotionFormatError(f"{path}:{number}: not a number in {_excerpt(line)}") from None
    if not times:
        raise MotionFormatError(f"{path}: no samples")
    times_s = np.asarray(times) - times[0]
    return Motion(times_s, np.asarray(points, dtype=np.float64), str(path))


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


# ----------------------------------------------------------------------------- CSV and NPY
def _columns_to_motion(table: np.ndarray, names: list[str] | None, rate_hz: float, factor: float,
                       path: Path) -> Motion:
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise MotionFormatError(f"{path}: rate_hz must be a positive number, got {rate_hz}")
    if len(table) < 2:
        raise MotionFormatError(f"{path}: needs at least two samples, got {len(table)}")
    if names:
        lower = [n.strip().lower() for n in names]
        try:
            xyz = [lower.index(c) for c in ("x", "y", "z")]
        except ValueError:
            raise MotionFormatError(f"{path}: header needs columns x, y, z (got {names})") from None
        time_col = next((lower.index(c) for c in ("t", "time", "timestamp", "time_s") if c in lower), None)
        used = max(xyz + ([time_col] if time_col is not None else []))
        if used >= table.shape[1]:
            raise MotionFormatError(f"{path}: the header puts column {names[used]!r} at position {used + 1}, "
                                    f"but the rows have {table.shape[1]} values")
    elif table.shape[1] == 3:
        xyz, time_col = [0, 1, 2], None
    elif table.shape[1] == 4:
        xyz, time_col = [1, 2, 3], 0
    else:
        raise MotionFormatError(f"{path}: expected 3 columns (x y z) or 4 (t x y z), got {table.shape[1]}")
    times = table[:, time_col] if time_col is not None else np.arange(len(table)) / rate_hz
    return Motion(np.asarray(times, dtype=np.float64) - times[0], table[:, xyz].astype(np.float64) * factor, str(path))


def load_csv(path: str | Path, rate_hz: float = 10.0, units: str = "m") -> Motion:
    """Positions as CSV (comma, semicolon, tab or space separated); ``t,x,y,z`` or ``x,y,z`` at ``rate_hz``.

    An optional header names the columns (``t``/``time``, ``x``, ``y``, ``z``; other columns are ignored).
    """
    path = Path(path)
    lines = [(number, ln) for number, ln in enumerate(_read_text(path).splitlines(), start=1)
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise MotionFormatError(f"{path}: empty file")
    split = lambda ln: [f for f in re.split(r"[,;\t ]+", ln.strip()) if f]  # noqa: E731
    names = split(lines[0][1]) if not all(_is_number(f) for f in split(lines[0][1])) else None
    rows: list[list[float]] = []
    for number, line in lines[1:] if names else lines:
        try:
            rows.append([float(f) for f in split(line)])
        except ValueError:
            raise MotionFormatError(f"{path}:{number}: not a number in {_excerpt(line)}") from None
        if len(rows[-1]) != len(rows[0]):
            raise MotionFormatError(f"{path}:{number}: {len(rows[-1])} values, the first row has {len(rows[0])}")
    table = np.asarray(rows, dtype=np.float64).reshape(len(rows), len(rows[0]) if rows else 0)
    return _columns_to_motion(table, names, rate_hz, _unit_factor(units, path), path)


def load_npy(path: str | Path, rate_hz: float = 10.0, units: str = "m") -> Motion:
    """A (T, 3) array of x y z at ``rate_hz`` or a (T, 4) array of t x y z."""
    path = Path(path)
    try:
        table = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:  # EOFError: an empty file
        raise MotionFormatError(f"{path}: {error}") from None
    if not isinstance(table, np.ndarray):  # an .npz archive under an .npy name
        table.close()
        raise MotionFormatError(f"{path}: an .npz archive, not one array")
    if not (np.issubdtype(table.dtype, np.integer) or np.issubdtype(table.dtype, np.floating)):
        raise MotionFormatError(f"{path}: expected an array of numbers, got dtype {table.dtype}")
    if table.ndim != 2:
        raise MotionFormatError(f"{path}: expected a 2-D array, got shape {table.shape}")
    return _columns_to_motion(table.astype(np.float64), None, rate_hz, _unit_factor(units, path), path)


# ----------------------------------------------------------------------------- BVH
_BVH_CHANNEL = re.compile(r"[xyz](position|rotation)", re.IGNORECASE)


@dataclass
class _BvhJoint:
    name: str
    parent: int
    offset: np.ndarray
    channels: list[str]


def _axis_rotation(axis: str, degrees: np.ndarray) -> np.ndarray:
    """(F, 3, 3) rotations about x, y or z."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    rows = {"x": [[one, zero, zero], [zero, c, -s], [zero, s, c]],
            "y": [[c, zero, s], [zero, one, zero], [-s, zero, c]],
            "z": [[c, -s, zero], [s, c, zero], [zero, zero, one]]}[axis]
    return np.moveaxis(np.asarray(rows), (0, 1), (-2, -1))


def load_bvh(path: str | Path, joint: str | None = None, units: str = "cm") -> Motion:
    """World positions of one joint of a BVH skeleton (forward kinematics over the hierarchy).

    ``joint`` picks the joint by name (default: the first whose name contains ``righthand``, else
    ``hand``, else the last end site). BVH files have no unit field; ``units`` says what they are in.
    """
    path = Path(path)
    tokens = _read_text(path).split()
    joints: list[_BvhJoint] = []
    stack: list[int] = []
    i = 0
    try:
        if tokens[i].upper() != "HIERARCHY":
            raise MotionFormatError(f"{path}: not a BVH file (no HIERARCHY)")
        i += 1
        pending_name = None
        while tokens[i].upper() != "MOTION":
            word = tokens[i].upper()
            if word in ("ROOT", "JOINT"):
                pending_name = tokens[i + 1]
                i += 2
            elif word == "END":  # End Site
                pending_name = f"{joints[stack[-1]].name}_end"
                i += 2
            elif word == "{":
                joints.append(_BvhJoint(pending_name or f"joint{len(joints)}", stack[-1] if stack else -1,
                                        np.zeros(3), []))
                stack.append(len(joints) - 1)
                i += 1
            elif word == "}":
                stack.pop()
                i += 1
            elif word == "OFFSET":
                joints[stack[-1]].offset = np.array([float(t) for t in tokens[i + 1:i + 4]])
                i += 4
            elif word == "CHANNELS":
                count = int(tokens[i + 1])
                if count < 0:  # would step the parser backwards, forever
                    raise MotionFormatError(f"{path}: negative channel count {count}")
                channels = tokens[i + 2:i + 2 + count]
                unknown = [name for name in channels if not _BVH_CHANNEL.fullmatch(name)]
                if unknown:
                    raise MotionFormatError(f"{path}: unknown channel {unknown[0]!r} "
                                            "(use Xposition ... Zrotation)")
                joints[stack[-1]].channels = channels
                i += 2 + count
            else:
                raise MotionFormatError(f"{path}: unexpected token {tokens[i]!r} in HIERARCHY")
        frames = int(tokens[i + 2])  # MOTION Frames: N
        frame_time = float(tokens[i + 5])  # Frame Time: dt
        values = np.asarray([float(t) for t in tokens[i + 6:]], dtype=np.float64)
    except MotionFormatError:  # a ValueError too, but already says what is wrong: not wrapped again
        raise
    except (IndexError, ValueError) as error:
        raise MotionFormatError(f"{path}: malformed BVH ({error})") from None
    channel_count = sum(len(j.channels) for j in joints)
    if channel_count == 0:
        raise MotionFormatError(f"{path}: the skeleton has no channels, so no motion")
    if frames < 2:
        raise MotionFormatError(f"{path}: needs at least two frames, got {frames}")
    if not (math.isfinite(frame_time) and frame_time > 0):
        raise MotionFormatError(f"{path}: Frame Time must be a positive number of seconds, got {frame_time}")
    if values.size != frames * channel_count:
        raise MotionFormatError(f"{path}: expected {frames} frames of {channel_count} channels, "
                                f"got {values.size} values")
    motion = values.reshape(frames, channel_count)

    target = _pick_bvh_joint(joints, joint, path)
    column = 0
    world_r: list[np.ndarray] = []
    world_p: list[np.ndarray] = []
    for j in joints:
        translation = np.tile(j.offset, (frames, 1))
        rotation = np.tile(np.eye(3), (frames, 1, 1))
        for name in j.channels:
            data = motion[:, column]
            column += 1
            kind, axis = name[1:].lower(), name[0].lower()
            if kind == "position":
                translation[:, "xyz".index(axis)] += data  # offset plus position channels
            elif kind == "rotation":
                rotation = rotation @ _axis_rotation(axis, data)
        if j.parent < 0:
            world_r.append(rotation)
            world_p.append(translation)
        else:
            pr, pp = world_r[j.parent], world_p[j.parent]
            world_p.append(pp + np.einsum("fij,fj->fi", pr, translation))
            world_r.append(pr @ rotation)
    times = np.arange(frames) * frame_time
    return Motion(times, world_p[target] * _unit_factor(units, path), str(path))


def _pick_bvh_joint(joints: list[_BvhJoint], joint: str | None, path: Path) -> int:
    names = [j.name.lower() for j in joints]
    if joint is not None:
        if joint.lower() not in names:
            raise MotionFormatError(f"{path}: no joint {joint!r} (joints: {', '.join(j.name for j in joints)})")
        return names.index(joint.lower())
    for key in ("righthand", "hand"):
        for index, name in enumerate(names):
            if key in name and not name.endswith("_end"):
                return index
    return len(joints) - 1


# ----------------------------------------------------------------------------- C3D
def load_c3d(path: str | Path, marker: str | int | None = None) -> Motion:
    """One marker's trajectory from a C3D file (Intel byte order; integer or float point data).

    ``marker`` is a POINT:LABELS name or an index (default: the first marker). Frames where the
    marker is invalid (negative residual) are dropped; the resampler interpolates over them.
    """
    path = Path(path)
    data = path.read_bytes()
    if len(data) < 512 or data[1] != 0x50:
        raise MotionFormatError(f"{path}: not a C3D file (bad header key)")
    param_block = data[0]
    if param_block < 2 or (param_block - 1) * 512 + 4 > len(data):
        raise MotionFormatError(f"{path}: not a C3D file (parameter block {param_block} is not "
                                f"within its {len(data)} bytes after the header)")
    processor = data[(param_block - 1) * 512 + 3]
    if processor != 84:
        raise MotionFormatError(f"{path}: only Intel-ordered C3D files are supported (processor {processor})")
    point_count, analog_per_frame, first_frame, last_frame = struct.unpack_from("<HHHH", data, 2)
    header_scale, header_data_start, _, header_rate = struct.unpack_from("<fHHf", data, 12)
    params = _c3d_parameters(data, param_block, path)
    # The POINT parameters override the header's copies; a crafted file may give them any type.
    scale = _c3d_point_number(params, "SCALE", header_scale, path)
    if scale == 0:
        raise MotionFormatError(f"{path}: POINT:SCALE is 0")
    frame_rate = _c3d_point_number(params, "RATE", header_rate, path)
    if frame_rate <= 0:
        raise MotionFormatError(f"{path}: POINT:RATE must be positive, got {frame_rate}")
    data_start_value = _c3d_point_number(params, "DATA_START", header_data_start, path)
    if data_start_value != int(data_start_value) or data_start_value < 2:
        raise MotionFormatError(f"{path}: POINT:DATA_START must be a block number after the header, "
                                f"got {data_start_value:g}")
    data_start = int(data_start_value)
    units = _c3d_point_text(params, "UNITS", "mm", path).strip() or "mm"
    labels = _c3d_point_labels(params, path)
    frames = last_frame - first_frame + 1
    if point_count == 0 or frames < 2:
        raise MotionFormatError(f"{path}: no point data")
    if isinstance(marker, str):
        stripped = [label.strip().lower() for label in labels]
        if marker.lower() not in stripped:
            raise MotionFormatError(f"{path}: no marker {marker!r} (markers: {', '.join(label.strip() for label in labels)})")
        index = stripped.index(marker.lower())
        if index >= point_count:
            raise MotionFormatError(f"{path}: marker {marker!r} is label {index} of POINT:LABELS, "
                                    f"but the file has only {point_count} points")
    else:
        index = int(marker or 0)
        if not 0 <= index < point_count:
            raise MotionFormatError(f"{path}: marker index {index} out of range (0..{point_count - 1})")
    is_float = scale < 0
    word, code = (4, "<f") if is_float else (2, "<h")
    frame_words = point_count * 4 + analog_per_frame
    offset = (data_start - 1) * 512
    needed = offset + frames * frame_words * word
    if len(data) < needed:
        raise MotionFormatError(f"{path}: truncated point data ({len(data)} bytes, need {needed})")
    raw = np.frombuffer(data, dtype=np.dtype(code[1]).newbyteorder("<"), count=frames * frame_words, offset=offset)
    raw = raw.reshape(frames, frame_words)[:, :point_count * 4].reshape(frames, point_count, 4).astype(np.float64)
    xyz = raw[:, index, :3] * (1.0 if is_float else scale)
    valid = raw[:, index, 3] >= 0
    if valid.sum() < 2:
        raise MotionFormatError(f"{path}: marker {index} has fewer than two valid frames")
    times = np.arange(frames) / frame_rate
    return Motion(times[valid] - times[valid][0], xyz[valid] * _unit_factor(units, path), str(path))


def _describe(value: object) -> str:
    """A short account of a parameter value for an error message (a crafted array may be huge)."""
    if isinstance(value, list):
        return f"an array of {len(value)} values"
    if isinstance(value, str):
        return f"the text {value[:32]!r}"
    return repr(value)


def _c3d_single(value: object) -> object:
    """A one-element array as its element: some writers store a scalar parameter with one dimension."""
    return value[0] if isinstance(value, list) and len(value) == 1 else value


def _c3d_point_number(params: dict[tuple[str, str], object], name: str, header_value: float, path: Path) -> float:
    """POINT:``name`` as one finite number, or the header's copy of it when the parameter is absent."""
    present = ("POINT", name) in params
    value = _c3d_single(params[("POINT", name)]) if present else header_value
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        where = f"parameter POINT:{name}" if present else f"header's POINT:{name}"
        raise MotionFormatError(f"{path}: the {where} should be one finite number, got {_describe(value)}")
    return float(value)


def _c3d_point_text(params: dict[tuple[str, str], object], name: str, default: str, path: Path) -> str:
    value = _c3d_single(params.get(("POINT", name), default))
    if not isinstance(value, str):
        raise MotionFormatError(f"{path}: the parameter POINT:{name} should be text, got {_describe(value)}")
    return value


def _c3d_point_labels(params: dict[tuple[str, str], object], path: Path) -> list[str]:
    value = params.get(("POINT", "LABELS"), [])
    if isinstance(value, str):
        return [value]
    labels = [label for label in value if isinstance(label, str)] if isinstance(value, list) else []
    if not isinstance(value, list) or len(labels) != len(value):
        raise MotionFormatError(f"{path}: the parameter POINT:LABELS should be text, got {_describe(value)}")
    return labels


def _c3d_parameters(data: bytes, block: int, path: Path) -> dict[tuple[str, str], object]:
    """The C3D parameter section as {(GROUP, NAME): value} (strings, numbers or lists of them)."""
    position = (block - 1) * 512 + 4
    groups: dict[int, str] = {}
    raw: list[tuple[int, str, object]] = []
    try:
        while True:
            name_length, group_id = struct.unpack_from("<bb", data, position)
            if name_length == 0:
                break
            name_length = abs(name_length)
            name = data[position + 2:position + 2 + name_length].decode("ascii", "replace").upper()
            offset_field = position + 2 + name_length
            (next_offset,) = struct.unpack_from("<h", data, offset_field)
            if group_id < 0:
                groups[-group_id] = name
            else:
                kind, dims = struct.unpack_from("<bB", data, offset_field + 2)
                if kind not in _C3D_ITEM_BYTES:
                    raise MotionFormatError(f"{path}: parameter {name!r} has unknown type {kind}")
                shape = list(struct.unpack_from(f"<{dims}B", data, offset_field + 4))
                start = offset_field + 4 + dims
                end = start + _C3D_ITEM_BYTES[kind] * math.prod(shape)
                if end > len(data):
                    raise MotionFormatError(f"{path}: parameter {name!r} runs past the end of the file")
                raw.append((group_id, name, _c3d_value(data[start:end], kind, shape)))
            if next_offset == 0:
                break
            if next_offset < 0:  # a pointer backwards (or onto itself) would loop forever on a crafted file
                raise MotionFormatError(f"{path}: parameter {name!r} points backwards ({next_offset}); not a C3D file")
            position = offset_field + next_offset
    except struct.error:
        raise MotionFormatError(f"{path}: truncated or malformed parameter section") from None
    return {(groups.get(g, str(g)), n): v for g, n, v in raw}


_C3D_ITEM_BYTES = {-1: 1, 1: 1, 2: 2, 4: 4}  # parameter type code (char, byte, int16, float32): bytes per item


def _c3d_value(chunk: bytes, kind: int, shape: list[int]) -> object:
    """One parameter's value from its ``chunk`` of exactly ``prod(shape)`` items: text or a list of
    texts (char arrays, one text per first-dimension row), a number or a flat list of numbers."""
    if kind == -1:
        if len(shape) <= 1:
            return chunk.decode("ascii", "replace")
        width = shape[0]
        if width == 0:
            return [""] * math.prod(shape[1:])
        return [chunk[k:k + width].decode("ascii", "replace") for k in range(0, len(chunk), width)]
    values = np.frombuffer(chunk, dtype={1: "<i1", 2: "<i2", 4: "<f4"}[kind])
    return values.tolist() if shape else values.item()


# ----------------------------------------------------------------------------- dispatch
def load_motion(path: str | Path, **options) -> Motion:
    """Read any supported motion file, chosen by its extension (.log, .csv/.txt, .npy, .bvh, .c3d)."""
    path = Path(path)
    if not path.is_file():
        raise MotionFormatError(f"{path}: no such motion file")
    loaders = {".log": load_log, ".csv": load_csv, ".txt": load_csv, ".npy": load_npy,
               ".bvh": load_bvh, ".c3d": load_c3d}
    loader = loaders.get(path.suffix.lower())
    if loader is None:
        raise MotionFormatError(f"{path}: unsupported motion format (use {', '.join(loaders)})")
    return loader(path, **options)
