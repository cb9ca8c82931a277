"""Nav2 state-lattice control sets: read, check, write and generate them.

A *control set* is the list of motion primitives a state-lattice planner
expands from every heading (Pivtoraiko & Kelly's term). Nav2's Smac lattice
planner reads it from a JSON file written by Nav2's generator
(``nav2_smac_planner/lattice_primitives``, format version 1.0):

* ``lattice_metadata``: ``motion_model`` (``ackermann``, ``diff`` or ``omni``),
  ``turning_radius`` and ``grid_resolution`` in metres, ``num_of_headings``,
  ``heading_angles`` (radians in [0, 2 pi), increasing; Nav2 spaces them
  unevenly so that a straight move at each of them ends on a lattice point),
  ``number_of_trajectories``, and whatever else the generator's config held
  (``stopping_threshold``, ``trajectory_distinctness_ratio``);
* ``primitives``: each with ``trajectory_id``, ``start_angle_index`` and
  ``end_angle_index`` (indices of ``heading_angles``), ``left_turn``,
  ``trajectory_radius``, ``trajectory_length``, ``arc_length``,
  ``straight_length`` (metres) and ``poses``: ``[x, y, yaw]`` in metres and
  radians relative to the start pose, which is the origin at the start heading.

:func:`parse_control_set` (:meth:`ControlSet.from_json`) checks such a file's text for
what a planner relies on (:data:`RULES`; each broken rule is one
:class:`gridnav.errors.ControlSetFormatError` naming the primitive and the rule);
:meth:`ControlSet.to_json` writes Nav2's layout; :func:`generate` makes a set for any robot
by Nav2's method. This module is the search core's and touches no file: reading and writing
the files is :mod:`gridnav.io.control_set`'s (``gridnav.lattice.load_control_set``,
``gridnav.lattice.save_control_set``).

>>> import gridnav
>>> text = gridnav.examples.path("nav2_lattice/diff_0.5m_5cm.json").read_bytes()
>>> cs = parse_control_set(text)
>>> cs.motion_model, cs.num_of_headings, cs.number_of_trajectories
('diff', 16, 104)
>>> [(p.end_heading, p.kind, p.end_cell) for p in cs.primitives[0]][:3]
[(13, 'arc', (10, -7)), (15, 'arc', (7, -2)), (15, 'turn_in_place', (0, 0))]
"""

from __future__ import annotations

import datetime
import json
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ControlSetFormatError, InvalidRequestError, InvalidTypeError, UnknownOptionError, shown

__all__ = [
    "ControlSet",
    "Primitive",
    "parse_control_set",
    "generate",
    "lattice_headings",
    "RULES",
    "MOTION_MODELS",
    "KINDS",
    "FORMAT_VERSION",
]

FORMAT_VERSION = 1.0
MOTION_MODELS = ("ackermann", "diff", "omni")
# What a primitive does: drive along an arc (with straight parts or not), drive straight, turn in place
# (diff, omni), slide sideways at a constant heading (omni).
KINDS = ("arc", "straight", "turn_in_place", "sideways")

# Nav2's generator writes x, y, the radius and the lengths rounded to 5 decimals (1e-5 m); yaws in full.
ROUNDING_M = 1e-5
ANGLE_TOLERANCE_RAD = 1e-6

# The rules a control set obeys, by the name its errors carry (ControlSetFormatError.rule), in the order
# they are checked. docs/lattice.md lists them.
RULES: dict[str, str] = {
    "json": "the file is UTF-8 JSON holding one object, without NaN or Infinity",
    "keys": "the keys Nav2's format has are there, with values of the right JSON type, and no others "
            "(lattice_metadata may hold more: they are kept)",
    "version": "version is 1.0",
    "motion_model": "motion_model is ackermann, diff or omni",
    "metadata": "turning_radius and grid_resolution are finite and positive (metres)",
    "headings": "num_of_headings equals the number of heading_angles, which lie in [0, 2 pi) and increase",
    "count": "number_of_trajectories equals the number of primitives",
    "ids": "no two primitives share a trajectory_id",
    "indices": "start_angle_index and end_angle_index are indices of heading_angles",
    "order": "primitives are listed by start heading in increasing order (Nav2 reads each heading's "
             "primitives as one run, the runs in heading order)",
    "coverage": "every heading has a primitive (a planner could not leave a heading without one)",
    "start": "the first pose is the start pose (the origin at the start heading) or one step from it: at most "
             "sqrt(2) * grid_resolution away, its yaw within the widest gap between neighbouring headings",
    "end": "the last pose lies on a lattice point: x and y are whole multiples of grid_resolution",
    "end_heading": "the last pose's yaw is heading_angles[end_angle_index]",
    "spacing": "consecutive poses lie at most sqrt(2) * grid_resolution apart (Nav2 collision-checks the poses "
               "more than a cell diagonal apart) and turn by at most the widest gap between neighbouring headings",
    "direction": "every step that moves goes forward along the pose's heading, or (omni) sideways",
    "turn_in_place": "a pose keeps its x, y and changes its yaw (a turn in place) only in diff and omni sets",
    "sideways": "a step slides sideways (perpendicular to a constant heading) only in omni sets",
    "curvature": "no step turns tighter than turning_radius (in every motion model: diff and omni turn sharper "
                 "only in place)",
    "kind": "a primitive moves, and either drives, turns in place or slides, not a mix of them",
    "radius": "trajectory_radius is 0 for a primitive without an arc, else at least turning_radius and no "
              "larger than the radius of its tightest step",
    "left_turn": "an arc's left_turn says whether it turns left (counter-clockwise)",
    "lengths": "lengths are >= 0, trajectory_length = arc_length + straight_length, a turn in place has length "
               "0, an arc's arc_length is trajectory_radius times the angle it turns, and trajectory_length is "
               "the length of the path the poses trace (for a slide: at least that, see docs/lattice.md)",
}

_TWO_PI = 2.0 * math.pi
_TOP_KEYS = ("version", "date_generated", "lattice_metadata", "primitives")
_META_KEYS = ("motion_model", "turning_radius", "grid_resolution", "num_of_headings", "heading_angles",
              "number_of_trajectories")
_PRIMITIVE_KEYS = ("trajectory_id", "start_angle_index", "end_angle_index", "left_turn", "trajectory_radius",
                   "trajectory_length", "arc_length", "straight_length", "poses")


def position_tolerance(grid_resolution: float) -> float:
    """How far (m) a pose may lie from where a rule puts it: twice Nav2's rounding plus 0.1 % of a cell."""
    return 2 * ROUNDING_M + 1e-3 * grid_resolution


# --------------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Primitive:
    """One motion primitive: how to go from a lattice pose at one heading to another lattice pose.

    ``poses`` is an (N, 3) read-only float64 array of ``x, y`` (m) and ``yaw`` (rad), relative to
    the start pose (the origin at ``heading_angles[start_heading]``), in the order driven; as in
    Nav2's files, the start pose itself is listed only by a turn in place. The last pose is the
    end: ``end_cell`` lattice steps away (``x / grid_resolution, y / grid_resolution``) at
    ``heading_angles[end_heading]``. The lengths are Nav2's (``trajectory_length``,
    ``arc_length``, ``straight_length``, m); ``radius`` is the arc's (``trajectory_radius``,
    0 without an arc); ``left_turn`` is Nav2's flag (true for straight moves and slides).
    ``kind`` (one of :data:`KINDS`) and ``end_cell`` are derived from the poses when the set is
    loaded or generated.
    """

    id: int
    start_heading: int
    end_heading: int
    poses: np.ndarray
    trajectory_length: float
    arc_length: float
    straight_length: float
    left_turn: bool
    radius: float
    kind: str
    end_cell: tuple[int, int]

    def __post_init__(self) -> None:
        poses = np.array(self.poses, dtype=np.float64)
        poses.setflags(write=False)
        object.__setattr__(self, "poses", poses)

    def _key(self) -> tuple:
        return (self.id, self.start_heading, self.end_heading, self.poses.shape, self.poses.tobytes(),
                self.trajectory_length, self.arc_length, self.straight_length, self.left_turn, self.radius,
                self.kind, self.end_cell)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Primitive):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        return (f"Primitive(id={self.id}, {self.kind} {self.start_heading} -> {self.end_heading}, "
                f"end_cell={self.end_cell}, length={self.trajectory_length}, poses={len(self.poses)})")

    def to_dict(self) -> dict[str, Any]:
        """The primitive as Nav2 writes it (its keys in Nav2's order)."""
        return {
            "trajectory_id": self.id,
            "start_angle_index": self.start_heading,
            "end_angle_index": self.end_heading,
            "left_turn": self.left_turn,
            "trajectory_radius": self.radius,
            "trajectory_length": self.trajectory_length,
            "arc_length": self.arc_length,
            "straight_length": self.straight_length,
            "poses": self.poses.tolist(),
        }


@dataclass(frozen=True)
class ControlSet:
    """A checked Nav2 control set: the lattice's metadata and the primitives of every heading.

    ``turning_radius`` and ``grid_resolution`` are in metres, ``heading_angles`` in radians
    (``[0, 2 pi)``, increasing); ``primitives[i]`` holds the primitives that start at heading
    ``i``, in the file's order. ``date_generated`` and ``extra_metadata`` (the other keys of
    ``lattice_metadata``, in order, such as Nav2's ``stopping_threshold``) are kept to be written
    back. Building one checks every rule of :data:`RULES` that is not about the file's JSON,
    raising :class:`gridnav.errors.ControlSetFormatError`; so every ``ControlSet`` obeys them.
    """

    motion_model: str
    turning_radius: float
    grid_resolution: float
    heading_angles: tuple[float, ...]
    primitives: tuple[tuple[Primitive, ...], ...]
    date_generated: str | None = None
    extra_metadata: tuple[tuple[str, Any], ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "heading_angles", tuple(float(a) for a in self.heading_angles))
        object.__setattr__(self, "primitives", tuple(tuple(group) for group in self.primitives))
        object.__setattr__(self, "extra_metadata", tuple((str(k), v) for k, v in self.extra_metadata))
        _check_control_set(self)

    @property
    def num_of_headings(self) -> int:
        return len(self.heading_angles)

    def __repr__(self) -> str:  # the primitives' poses would fill pages
        return (f"ControlSet({self.motion_model}, turning_radius={self.turning_radius:g}, "
                f"grid_resolution={self.grid_resolution:g}, {self.num_of_headings} headings, "
                f"{self.number_of_trajectories} primitives)")

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:  # IPython's (and hypothesis's) pretty printers
        printer.text(repr(self))

    @property
    def number_of_trajectories(self) -> int:
        return sum(len(group) for group in self.primitives)

    def __iter__(self) -> Iterator[Primitive]:
        """Every primitive, by start heading and then in the file's order."""
        for group in self.primitives:
            yield from group

    def to_dict(self) -> dict[str, Any]:
        """The set as Nav2's generator writes it: its keys, their order, version 1.0."""
        meta: dict[str, Any] = {"motion_model": self.motion_model, "turning_radius": self.turning_radius,
                                "grid_resolution": self.grid_resolution}
        extra = dict(self.extra_metadata)
        # Nav2 writes its config keys first, in the config's order, then the two it computes.
        if "stopping_threshold" in extra:
            meta["stopping_threshold"] = extra.pop("stopping_threshold")
        meta["num_of_headings"] = self.num_of_headings
        meta.update(extra)
        meta["heading_angles"] = list(self.heading_angles)
        meta["number_of_trajectories"] = self.number_of_trajectories
        document: dict[str, Any] = {"version": FORMAT_VERSION}
        if self.date_generated is not None:
            document["date_generated"] = self.date_generated
        document["lattice_metadata"] = meta
        document["primitives"] = [p.to_dict() for p in self]
        return document

    def to_json(self) -> str:
        """The file's text: Nav2's generator's layout (``json.dump(indent="\\t")``) and a final newline."""
        return json.dumps(self.to_dict(), indent="\t") + "\n"

    @classmethod
    def from_json(cls, text: str | bytes) -> "ControlSet":
        """A set from a control-set file's text (what :meth:`to_json` writes), checked by every rule.

        ``text`` is the file's ``str`` or its UTF-8 ``bytes``. The first rule of :data:`RULES`
        broken raises :class:`gridnav.errors.ControlSetFormatError` naming the primitive and the
        rule; reading the file is the file layer's (:func:`gridnav.lattice.load_control_set`).
        """
        return parse_control_set(text)


# --------------------------------------------------------------------------------------------------------
# Reading


def parse_control_set(text: str | bytes) -> ControlSet:
    """Check a Nav2 control-set file's text (``str``, or the file's bytes as UTF-8) and make the set.

    Every rule of :data:`RULES` is checked; the first one broken raises
    :class:`gridnav.errors.ControlSetFormatError` naming the primitive (its ``trajectory_id``) and
    the rule. The file layer (:func:`gridnav.io.control_set.load_control_set`) reads the file and
    adds its path to the error.
    """
    if isinstance(text, (bytes, bytearray, memoryview)):
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as err:
            raise ControlSetFormatError("json", f"not UTF-8 text ({err.reason} at byte {err.start})") from None
    if not isinstance(text, str):
        raise InvalidTypeError(f"a control set's text must be str or bytes, got {shown(text)}")
    try:
        document = json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as err:
        raise ControlSetFormatError("json", f"not JSON: {err.msg} at line {err.lineno} column {err.colno}") from None
    except _ConstantError as err:
        raise ControlSetFormatError("json", f"{err} is not a number JSON allows; write a finite number") from None
    except RecursionError:
        raise ControlSetFormatError("json", "nested too deeply to be a control set") from None
    return _from_document(document)


class _ConstantError(ValueError):
    pass


def _refuse_constant(name: str) -> float:
    raise _ConstantError(name)


def _fail(rule: str, message: str, primitive: int | None = None) -> ControlSetFormatError:
    return ControlSetFormatError(rule, message, primitive=primitive)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _number(value: object, name: str, primitive: int | None = None) -> float:
    if not _is_number(value):
        raise _fail("keys", f"{name} must be a number, got {shown(value)}", primitive)
    number = float(value)  # type: ignore[arg-type]
    if not math.isfinite(number):
        raise _fail("keys", f"{name} must be finite, got {shown(value)}", primitive)
    return number


def _object(value: object, name: str, keys: Sequence[str], optional: Sequence[str] = (),
            extra_allowed: bool = False, primitive: int | None = None) -> dict:
    if not isinstance(value, dict):
        raise _fail("keys", f"{name} must be a JSON object, got {shown(value)}", primitive)
    missing = [k for k in keys if k not in value]
    if missing:
        raise _fail("keys", f"{name} has no {', '.join(missing)}; Nav2's format needs "
                            f"{', '.join(keys)}", primitive)
    unknown = [k for k in value if k not in keys and k not in optional]
    if unknown and not extra_allowed:
        raise _fail("keys", f"{name} has unknown keys {', '.join(map(repr, unknown))}; Nav2's format has "
                            f"{', '.join((*keys, *optional))}", primitive)
    return value


def _from_document(document: object) -> ControlSet:
    """A :class:`ControlSet` from a parsed Nav2 file (dicts, lists and numbers), or the rule it breaks."""
    if not isinstance(document, dict):
        raise _fail("json", f"the file holds {type(document).__name__}, not a JSON object")
    _object(document, "the file", ("version", "lattice_metadata", "primitives"), ("date_generated",))
    version = document["version"]
    if not ((_is_number(version) and version == FORMAT_VERSION) or version == "1.0"):
        raise _fail("version", f"version is {shown(version)}; gridnav reads Nav2's format version 1.0")
    date = document.get("date_generated")
    if date is not None and not isinstance(date, str):
        raise _fail("keys", f"date_generated must be a string (YYYY-MM-DD), got {shown(date)}")
    meta = _object(document["lattice_metadata"], "lattice_metadata", _META_KEYS, extra_allowed=True)
    model = meta["motion_model"]
    if model not in MOTION_MODELS:
        raise _fail("motion_model", f"motion_model is {shown(model)}; Nav2's models are {', '.join(MOTION_MODELS)}")
    radius = _number(meta["turning_radius"], "turning_radius")
    resolution = _number(meta["grid_resolution"], "grid_resolution")
    count = meta["num_of_headings"]
    if not _is_int(count):
        raise _fail("keys", f"num_of_headings must be an integer, got {shown(count)}")
    angles = meta["heading_angles"]
    if not isinstance(angles, list):
        raise _fail("keys", f"heading_angles must be a list of numbers, got {shown(angles)}")
    headings = tuple(_number(a, f"heading_angles[{i}]") for i, a in enumerate(angles))
    if count != len(headings):
        raise _fail("headings", f"num_of_headings is {count} but heading_angles holds {len(headings)} angles")
    listed = document["primitives"]
    if not isinstance(listed, list):
        raise _fail("keys", f"primitives must be a list, got {shown(listed)}")
    stated = meta["number_of_trajectories"]
    if not _is_int(stated):
        raise _fail("keys", f"number_of_trajectories must be an integer, got {shown(stated)}")
    if stated != len(listed):
        raise _fail("count", f"number_of_trajectories is {stated} but the file lists {len(listed)} primitives")
    extra = tuple((k, v) for k, v in meta.items() if k not in _META_KEYS)
    _check_metadata(model, radius, resolution, headings)
    raw = [_raw_primitive(entry, i, len(headings)) for i, entry in enumerate(listed)]
    groups: list[list[Primitive]] = [[] for _ in headings]
    last_start = 0
    for fields in raw:
        if fields["start_heading"] < last_start:
            raise _fail("order", f"starts at heading {fields['start_heading']} after a primitive of heading "
                                 f"{last_start}; list the primitives by start heading, in increasing order",
                        fields["id"])
        last_start = fields["start_heading"]
        groups[last_start].append(_primitive(fields, headings, resolution))
    return ControlSet(model, radius, resolution, headings, tuple(tuple(g) for g in groups), date, extra)


def _raw_primitive(entry: object, position: int, num_headings: int) -> dict[str, Any]:
    """The fields of one listed primitive, typed and in range, or the rule they break."""
    name = f"primitives[{position}]"
    if not isinstance(entry, dict):
        raise _fail("keys", f"{name} must be a JSON object, got {shown(entry)}")
    ident = entry.get("trajectory_id")
    if not isinstance(ident, int) or isinstance(ident, bool) or ident < 0:
        raise _fail("keys", f"{name} needs a trajectory_id, a non-negative integer; it has {shown(ident)}")
    _object(entry, f"{name}", _PRIMITIVE_KEYS, primitive=ident)
    out: dict[str, Any] = {"id": ident}
    for key, field_name in (("start_angle_index", "start_heading"), ("end_angle_index", "end_heading")):
        value = entry[key]
        if not _is_int(value):
            raise _fail("keys", f"{key} must be an integer, got {shown(value)}", ident)
        if not 0 <= value < num_headings:
            raise _fail("indices", f"{key} is {value}, not an index of the {num_headings} heading_angles "
                                   f"(0..{num_headings - 1})", ident)
        out[field_name] = value
    if not isinstance(entry["left_turn"], bool):
        raise _fail("keys", f"left_turn must be true or false, got {shown(entry['left_turn'])}", ident)
    out["left_turn"] = entry["left_turn"]
    for key in ("trajectory_radius", "trajectory_length", "arc_length", "straight_length"):
        out[key] = _number(entry[key], key, ident)
    poses = entry["poses"]
    if not isinstance(poses, list) or not poses:
        raise _fail("keys", f"poses must be a non-empty list of [x, y, yaw], got {shown(poses)}", ident)
    for k, pose in enumerate(poses):
        if not isinstance(pose, list) or len(pose) != 3:
            raise _fail("keys", f"poses[{k}] must be [x, y, yaw], got {shown(pose)}", ident)
        for v in pose:
            _number(v, f"poses[{k}]", ident)
    out["poses"] = np.array(poses, dtype=np.float64)
    return out


def _primitive(fields: dict[str, Any], headings: tuple[float, ...], resolution: float) -> Primitive:
    """A :class:`Primitive` from checked fields, its kind and end cell derived from the poses."""
    steps = _Steps(fields["poses"], headings[fields["start_heading"]], resolution)
    return Primitive(fields["id"], fields["start_heading"], fields["end_heading"], fields["poses"],
                     fields["trajectory_length"], fields["arc_length"], fields["straight_length"],
                     fields["left_turn"], fields["trajectory_radius"], steps.kind(), steps.end_cell())


# --------------------------------------------------------------------------------------------------------
# Checking


def _wrap(angle: Any) -> Any:
    """Angles in [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % _TWO_PI - math.pi


def _widest_gap(headings: Sequence[float]) -> float:
    gaps = np.diff(np.append(headings, headings[0] + _TWO_PI))
    return float(gaps.max())


def _check_metadata(model: str, radius: float, resolution: float, headings: Sequence[float]) -> None:
    if model not in MOTION_MODELS:
        raise _fail("motion_model", f"motion_model is {shown(model)}; Nav2's models are {', '.join(MOTION_MODELS)}")
    for name, value in (("turning_radius", radius), ("grid_resolution", resolution)):
        if not (_is_number(value) and math.isfinite(value) and value > 0):
            raise _fail("metadata", f"{name} is {shown(value)}; it must be a positive number of metres")
    if not headings:
        raise _fail("headings", "heading_angles is empty; a lattice needs at least one heading")
    for i, angle in enumerate(headings):
        if not (math.isfinite(angle) and 0 <= angle < _TWO_PI):
            raise _fail("headings", f"heading_angles[{i}] is {angle!r}, outside [0, 2 pi) radians")
        if i and angle <= headings[i - 1]:
            raise _fail("headings", f"heading_angles[{i}] = {angle!r} does not exceed heading_angles[{i - 1}] = "
                                    f"{headings[i - 1]!r}; list the headings in increasing order")


class _Steps:
    """The steps of a primitive, from the start pose through every listed pose, measured once."""

    def __init__(self, poses: np.ndarray, start_yaw: float, resolution: float):
        self.poses = poses
        self.resolution = resolution
        self.tol = position_tolerance(resolution)
        self.points = np.vstack([[0.0, 0.0, start_yaw], poses])
        delta = np.diff(self.points[:, :2], axis=0)
        self.dist = np.hypot(delta[:, 0], delta[:, 1])
        self.dpsi = _wrap(np.diff(self.points[:, 2]))
        self.theta = np.arctan2(delta[:, 1], delta[:, 0])
        self.moving = self.dist > self.tol
        self.turning = np.abs(self.dpsi) > ANGLE_TOLERANCE_RAD
        with np.errstate(divide="ignore"):
            self.dir_tol = np.arcsin(np.minimum(1.0, 2 * self.tol / self.dist)) + ANGLE_TOLERANCE_RAD
        mid = self.points[:-1, 2] + self.dpsi / 2
        self.forward = self.moving & (np.abs(_wrap(self.theta - mid)) <= np.abs(self.dpsi) / 2 + self.dir_tol)
        off_heading = np.abs(_wrap(self.theta - self.points[:-1, 2]))
        self.side = (self.moving & ~self.forward & ~self.turning
                     & (np.abs(off_heading - math.pi / 2) <= self.dir_tol))
        self.rotate = ~self.moving & self.turning
        # The radius of the circle through both ends of a step tangent to both yaws, widened by the
        # rounding of the positions: the largest radius the step may have (inf when it does not turn).
        with np.errstate(divide="ignore"):
            self.radius_hi = np.where(self.forward & self.turning,
                                      (self.dist + 2 * self.tol) / (2 * np.sin(np.abs(self.dpsi) / 2)), np.inf)

    def kind(self) -> str:
        drives, rotates, slides = bool(self.forward.any()), bool(self.rotate.any()), bool(self.side.any())
        if rotates and not (drives or slides):
            return "turn_in_place"
        if slides and not (drives or rotates):
            return "sideways"
        if drives and not (rotates or slides):
            return "arc" if bool((self.forward & self.turning).any()) else "straight"
        return "mixed" if (drives or rotates or slides) else "still"

    def end_cell(self) -> tuple[int, int]:
        x, y = self.poses[-1, :2] / self.resolution
        if not (abs(x) < 2**52 and abs(y) < 2**52):
            return (0, 0)  # the end rule reports it
        return (int(round(x)), int(round(y)))

    def path_length(self) -> float:
        """The length of the path through the poses, each driving step taken as a circular arc."""
        half = np.abs(self.dpsi) / 2
        with np.errstate(invalid="ignore", divide="ignore"):
            factor = np.where(half > 1e-12, half / np.sin(half), 1.0)
        length = np.where(self.forward, self.dist * factor, np.where(self.side, self.dist, 0.0))
        return float(length.sum())


def _degrees(angle: float) -> str:
    return f"{math.degrees(angle):.2f} deg"


def _pose(p: np.ndarray) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g})"


def _step_problem(steps: _Steps, i: int, model: str, turning_radius: float, max_turn: float) -> tuple[str, str] | None:
    """The first rule step ``i`` breaks and why, or None."""
    a, b = steps.points[i], steps.points[i + 1]
    where = f"from {_pose(a)} to {_pose(b)}"
    bound = math.sqrt(2) * steps.resolution + steps.tol
    if steps.dist[i] > bound:
        return "spacing", (f"the poses {where} lie {steps.dist[i]:.6g} m apart, more than sqrt(2) * "
                           f"grid_resolution = {math.sqrt(2) * steps.resolution:.6g} m")
    if abs(steps.dpsi[i]) > max_turn + ANGLE_TOLERANCE_RAD:
        return "spacing", (f"the poses {where} turn by {_degrees(abs(steps.dpsi[i]))}, more than the widest gap "
                           f"between neighbouring headings ({_degrees(max_turn)})")
    if steps.moving[i] and not (steps.forward[i] or steps.side[i]):
        return "direction", (f"the step {where} moves towards {_degrees(steps.theta[i])} while heading "
                             f"{_degrees(a[2])} to {_degrees(b[2])}: neither forward nor sideways")
    if steps.rotate[i] and model == "ackermann":
        return "turn_in_place", f"the step {where} turns in place, which an ackermann set cannot do"
    if steps.side[i] and model != "omni":
        return "sideways", f"the step {where} slides sideways, which only an omni set can do"
    if steps.radius_hi[i] < turning_radius * (1 - 1e-9):
        return "curvature", (f"the step {where} turns on a radius of {steps.radius_hi[i]:.6g} m, tighter than "
                             f"turning_radius = {turning_radius:g} m")
    return None


def _check_primitive(p: Primitive, cs: ControlSet, max_turn: float) -> None:
    """Raise the first rule of :data:`RULES` that primitive ``p`` of ``cs`` breaks."""
    headings, res = cs.heading_angles, cs.grid_resolution
    if not 0 <= p.start_heading < len(headings) or not 0 <= p.end_heading < len(headings):
        raise _fail("indices", f"its headings {p.start_heading} -> {p.end_heading} are not indices of the "
                               f"{len(headings)} heading_angles", p.id)
    poses = p.poses
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) == 0 or not np.isfinite(poses).all():
        raise _fail("keys", f"poses must be a non-empty list of finite [x, y, yaw], got shape {poses.shape}", p.id)
    steps = _Steps(poses, headings[p.start_heading], res)
    start = steps.points[0]
    # 1) the ends
    if not steps.moving[0]:
        if steps.turning[0]:
            raise _fail("start", f"the first pose {_pose(poses[0])} is at the origin, so it must be the start pose "
                                 f"itself, with the start heading {start[2]!r} (heading_angles[{p.start_heading}])",
                        p.id)
    elif (steps.dist[0] > math.sqrt(2) * res + steps.tol
          or abs(steps.dpsi[0]) > max_turn + ANGLE_TOLERANCE_RAD):
        raise _fail("start", f"the first pose {_pose(poses[0])} is not one step from the start pose {_pose(start)} "
                             f"(heading_angles[{p.start_heading}]): {steps.dist[0]:.6g} m and "
                             f"{_degrees(abs(steps.dpsi[0]))} away", p.id)
    end = poses[-1]
    cell = np.round(end[:2] / res)
    off = float(np.abs(end[:2] - cell * res).max())
    if not off <= steps.tol:
        raise _fail("end", f"the last pose ({end[0]!r}, {end[1]!r}) is not on the {res:g} m lattice (off by "
                           f"{off:.3g} m, more than {steps.tol:.3g} m)", p.id)
    if abs(float(_wrap(end[2] - headings[p.end_heading]))) > ANGLE_TOLERANCE_RAD:
        raise _fail("end_heading", f"the last pose has yaw {end[2]!r}, not heading_angles[{p.end_heading}] = "
                                   f"{headings[p.end_heading]!r}", p.id)
    # 2) every step, the first one (from the start pose) included
    for i in range(len(steps.dist)):
        problem = _step_problem(steps, i, cs.motion_model, cs.turning_radius, max_turn)
        if problem is not None:
            raise _fail(problem[0], problem[1], p.id)
    kind = steps.kind()
    if kind == "still":
        raise _fail("kind", "it does not move: every pose is the start pose", p.id)
    if kind == "mixed":
        raise _fail("kind", "it mixes driving, turning in place and sliding; a primitive does one of them", p.id)
    if p.kind != kind or p.end_cell != steps.end_cell():
        raise _fail("kind", f"it is {kind} to cell {steps.end_cell()}, not {p.kind} to {p.end_cell} as it says",
                    p.id)
    # 3) the stated fields
    if kind == "arc":
        tightest = float(steps.radius_hi.min())
        if p.radius < cs.turning_radius * (1 - 1e-9) - ROUNDING_M:
            raise _fail("radius", f"trajectory_radius is {p.radius!r} m, below turning_radius = "
                                  f"{cs.turning_radius:g} m", p.id)
        if p.radius > tightest + ROUNDING_M:
            raise _fail("radius", f"trajectory_radius is {p.radius!r} m, but its poses turn on a radius of "
                                  f"{tightest:.6g} m", p.id)
    elif abs(p.radius) > ROUNDING_M:
        raise _fail("radius", f"trajectory_radius is {p.radius!r} m, but a {kind.replace('_', ' ')} has no arc "
                              "(Nav2 writes 0)", p.id)
    turned = float(steps.dpsi.sum())
    if kind == "arc" and p.left_turn != (turned > 0):
        raise _fail("left_turn", f"left_turn is {str(p.left_turn).lower()} but it turns "
                                 f"{'left' if turned > 0 else 'right'} by {_degrees(abs(turned))}", p.id)
    _check_lengths(p, steps, kind, turned)


def _check_lengths(p: Primitive, steps: _Steps, kind: str, turned: float) -> None:
    def fail(message: str) -> ControlSetFormatError:
        return _fail("lengths", message, p.id)

    values = {"trajectory_length": p.trajectory_length, "arc_length": p.arc_length,
              "straight_length": p.straight_length}
    for name, value in values.items():
        if value < 0:
            raise fail(f"{name} is {value!r}, below 0")
    if abs(p.trajectory_length - p.arc_length - p.straight_length) > 3 * ROUNDING_M:
        raise fail(f"trajectory_length = {p.trajectory_length!r} is not arc_length + straight_length = "
                   f"{p.arc_length + p.straight_length!r}")
    tolerance = 3 * ROUNDING_M + 2 * steps.tol * len(steps.dist)
    if kind == "turn_in_place":
        if p.trajectory_length > ROUNDING_M:
            raise fail(f"trajectory_length is {p.trajectory_length!r} m for a turn in place; it is 0 (Nav2 "
                       "charges a primitive shorter than 1e-4 m as a rotation)")
        return
    if kind != "arc" and p.arc_length > ROUNDING_M:
        raise fail(f"arc_length is {p.arc_length!r} m for a {kind.replace('_', ' ')}; it is 0")
    if kind == "arc" and abs(p.arc_length - p.radius * abs(turned)) > tolerance:
        raise fail(f"arc_length is {p.arc_length!r} m, not trajectory_radius * the angle turned = "
                   f"{p.radius * abs(turned):.6g} m")
    path = steps.path_length()
    if p.trajectory_length < path - tolerance:
        raise fail(f"trajectory_length is {p.trajectory_length!r} m, shorter than the {path:.6g} m the poses "
                   "trace")
    if kind != "sideways" and p.trajectory_length > path + tolerance:
        raise fail(f"trajectory_length is {p.trajectory_length!r} m, longer than the {path:.6g} m the poses "
                   "trace")


def _check_control_set(cs: ControlSet) -> None:
    """Raise the first rule of :data:`RULES` that ``cs`` breaks (the JSON ones excepted)."""
    _check_metadata(cs.motion_model, cs.turning_radius, cs.grid_resolution, cs.heading_angles)
    if len(cs.primitives) != len(cs.heading_angles):
        raise _fail("headings", f"primitives holds {len(cs.primitives)} groups for {len(cs.heading_angles)} "
                                "headings; give one group per heading")
    max_turn = _widest_gap(cs.heading_angles)
    seen: set[int] = set()
    for index, group in enumerate(cs.primitives):
        for p in group:
            if not isinstance(p, Primitive):
                raise InvalidTypeError(f"primitives must hold Primitive objects, got {shown(p)}")
            if p.id in seen:
                raise _fail("ids", f"trajectory_id {p.id} is used twice; give every primitive its own", p.id)
            seen.add(p.id)
            if p.start_heading != index:
                raise _fail("order", f"it starts at heading {p.start_heading} but is listed with heading {index}",
                            p.id)
            _check_primitive(p, cs, max_turn)
    for index, group in enumerate(cs.primitives):
        if not group:
            raise _fail("coverage", f"heading {index} ({cs.heading_angles[index]!r} rad) has no primitive; a "
                                    "planner could not leave it")


# --------------------------------------------------------------------------------------------------------
# Generating


def lattice_headings(num_of_headings: int) -> tuple[float, ...]:
    """Nav2's heading angles for ``num_of_headings`` bins (a multiple of 8), in [0, 2 pi), increasing.

    Not evenly spaced: the angles point from the centre of a square of side ``num_of_headings / 4``
    to the lattice points on its border, so a straight move at any of them ends on a lattice point
    (Nav2's generator, ``angle discretization``).

    >>> [round(math.degrees(a), 2) for a in lattice_headings(16)][:5]
    [0.0, 26.57, 45.0, 63.43, 90.0]
    """
    half = _headings_argument(num_of_headings) // 8
    points = [(x, y) for x in range(-half, half + 1) for y in range(-half, half + 1)
              if max(abs(x), abs(y)) == half]
    return tuple(sorted(math.atan2(y, x) % _TWO_PI for x, y in points))


def _headings_argument(num_of_headings: object) -> int:
    if not _is_int(num_of_headings):
        raise InvalidTypeError(f"num_of_headings must be an integer, got {shown(num_of_headings)}")
    if num_of_headings < 8 or num_of_headings % 8:  # type: ignore[operator]
        raise InvalidRequestError(f"num_of_headings is {num_of_headings}; Nav2's headings come in multiples of 8 "
                                  "(8, 16, 32, ...): give one")
    return num_of_headings  # type: ignore[return-value]


def _metres(value: object, name: str) -> float:
    if not _is_number(value):
        raise InvalidTypeError(f"{name} must be a number of metres, got {shown(value)}")
    number = float(value)  # type: ignore[arg-type]
    if not (math.isfinite(number) and number > 0):
        raise InvalidRequestError(f"{name} is {shown(value)}; it must be a positive number of metres")
    return number


@dataclass(frozen=True)
class _Arc:
    """A path from the origin at heading ``h0`` to ``end`` at heading ``h1``: straight, arc, straight."""

    h0: float
    h1: float
    end: tuple[float, float]
    first: float   # length of the straight before the arc (m)
    arc: float     # length of the arc (m)
    last: float    # length of the straight after it (m)
    radius: float  # 0 for a straight move
    left: bool

    @property
    def length(self) -> float:
        return self.first + self.arc + self.last

    def sample(self, spacing: float, min_steps: int = 1) -> np.ndarray:
        """Poses every ``spacing`` m or so (exactly: the length over a whole number of steps), the start
        excluded and the end exact."""
        steps = max(min_steps, 1, int(round(self.length / spacing)))
        s = self.length * np.arange(1, steps + 1) / steps
        c0, s0 = math.cos(self.h0), math.sin(self.h0)
        c1, s1 = math.cos(self.h1), math.sin(self.h1)
        out = np.empty((steps, 3))
        # the first straight
        x, y, yaw = s * c0, s * s0, np.full(steps, self.h0)
        if self.radius > 0:
            sign = 1.0 if self.left else -1.0
            ax, ay = self.first * c0, self.first * s0  # where the arc starts
            cx, cy = ax - sign * self.radius * s0, ay + sign * self.radius * c0  # its centre
            on_arc = (s > self.first) & (s <= self.first + self.arc)
            psi = self.h0 + sign * (s - self.first) / self.radius
            x = np.where(on_arc, cx + sign * self.radius * np.sin(psi), x)
            y = np.where(on_arc, cy - sign * self.radius * np.cos(psi), y)
            yaw = np.where(on_arc, psi, yaw)
            after = s > self.first + self.arc
            back = self.length - s
            x = np.where(after, self.end[0] - back * c1, x)
            y = np.where(after, self.end[1] - back * s1, y)
            yaw = np.where(after, self.h1, yaw)
        out[:, 0], out[:, 1], out[:, 2] = x, y, yaw
        out[-1] = (self.end[0], self.end[1], self.h1)
        return out


def _plan_arc(h0: float, h1: float, end: tuple[float, float], turning_radius: float) -> _Arc | None:
    """The path Nav2's trajectory generator fits from (0, 0, h0) to (end, h1), or None if none keeps the radius.

    The lines through the start along ``h0`` and through the end along ``h1`` meet at ``I``, ``a``
    metres ahead of the start and ``b`` metres before the end. The tightest circle tangent to both
    lines that both ends can reach touches them ``t = min(a, b)`` from ``I``; its radius is
    ``t / tan(turn / 2)`` and must be at least the turning radius. The rest of the longer side is
    driven straight.
    """
    px, py = end
    turn = math.remainder(h1 - h0, _TWO_PI)
    c0, s0, c1, s1 = math.cos(h0), math.sin(h0), math.cos(h1), math.sin(h1)
    if abs(turn) < 1e-12:
        distance = math.hypot(px, py)
        if distance > 0 and abs(c0 * py - s0 * px) <= 1e-9 * distance and c0 * px + s0 * py > 0:
            return _Arc(h0, h0, end, distance, 0.0, 0.0, 0.0, True)
        return None
    det = c0 * s1 - s0 * c1  # sin(turn)
    if abs(det) < 1e-12:
        return None  # opposite headings
    a = (px * s1 - py * c1) / det   # I = a * (c0, s0)
    b = (c0 * py - s0 * px) / det   # end = I + b * (c1, s1)
    if a <= 0 or b <= 0:
        return None
    t = min(a, b)
    radius = t / math.tan(abs(turn) / 2)
    if radius < turning_radius * (1 - 1e-9):
        return None
    return _Arc(h0, h1, end, a - t, radius * abs(turn), b - t, radius, turn > 0)


def _wave_front(k: int) -> list[tuple[int, int]]:
    """The lattice points ``k`` steps out in the first quadrant (max(i, j) = k), in Nav2's order."""
    points = []
    for i in range(k):
        points += [(k, i), (i, k)]
    return points + [(k, k)]


def _is_distinct(samples: np.ndarray, ends: np.ndarray, distance: float, rotation: float) -> bool:
    """Whether no segment of the sampled path passes within ``distance`` of an end pose of ``ends`` while
    its heading is within ``rotation`` of that pose's (so the path is not that primitive followed by more)."""
    if len(ends) == 0 or len(samples) < 2:
        return True
    low, high = samples[:, :2].min(axis=0) - distance, samples[:, :2].max(axis=0) + distance
    ends = ends[((ends[:, :2] >= low) & (ends[:, :2] <= high)).all(axis=1)]  # the others are too far
    if len(ends) == 0:
        return True
    p1, p2, yaw = samples[:-1, None, :2], samples[1:, None, :2], samples[:-1, None, 2]
    seg = p2 - p1
    q = ends[None, :, :2]
    length2 = (seg ** 2).sum(axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(length2 > 0, ((q - p1) * seg).sum(axis=2) / length2, 0.0)
    t = np.clip(t, 0.0, 1.0)
    gap = q - (p1 + t[..., None] * seg)
    near = gap[..., 0] ** 2 + gap[..., 1] ** 2 < distance * distance
    aligned = np.abs(_wrap(yaw - ends[None, :, 2])) < rotation
    return not bool((near & aligned).any())


def generate(motion: str, turning_radius: float, grid_resolution: float, num_of_headings: int = 16, *,
             stopping_threshold: int = 5, date_generated: str | None = None) -> ControlSet:
    """A control set for a robot, made by Nav2's method: a near-minimal spanning set of arcs.

    ``motion`` is ``"ackermann"`` (drives forward on arcs no tighter than ``turning_radius``),
    ``"diff"`` (also turns in place by one heading either way) or ``"omni"`` (also slides
    sideways, left and right); ``turning_radius`` and ``grid_resolution`` are in metres (the
    resolution is the costmap's); ``num_of_headings`` is a multiple of 8 (:func:`lattice_headings`).

    The method is Nav2's lattice generator's, after Pivtoraiko and Kelly, "Generating near
    minimal spanning control sets for constrained motion planning in discrete state spaces"
    (IROS 2005): for each start heading from 0 to 90 degrees, lattice points are tried on square
    wave fronts of growing size (from the length of the sharpest turn by the smallest heading
    gap), at every end heading within 90 degrees, nearest first; the path to each is a straight
    line, or an arc of radius at least ``turning_radius`` between straight parts (Nav2's
    trajectory generator, :func:`_plan_arc`). A path joins the set unless it passes within half a
    cell of an end pose already in the set, at a heading within half a heading bin of it: then it
    is that primitive followed by others, and the set spans without it. The search stops after
    ``stopping_threshold`` wave fronts that add nothing. The other quadrants are mirror images.
    Where Nav2's method fails, gridnav departs from it (docs/lattice.md): the first wave front
    lies far enough out that the shortest straight move cannot prune every turn, a heading left
    without a turn to a neighbouring heading keeps the first one found, and an arc that would turn
    by more than a heading gap in a cell gets more poses.
    Poses are spaced about ``grid_resolution`` apart, ``x``, ``y`` and lengths rounded to 5
    decimals as Nav2 writes them. The set is checked against :data:`RULES` like a loaded one.
    ``date_generated`` defaults to today (``YYYY-MM-DD``).

    >>> cs = generate("diff", turning_radius=0.5, grid_resolution=0.05)
    >>> cs.number_of_trajectories, [len(cs.primitives[i]) for i in range(4)]
    (112, [7, 7, 7, 7])
    """
    if motion not in MOTION_MODELS:
        raise UnknownOptionError("motion model", motion, MOTION_MODELS)
    radius = _metres(turning_radius, "turning_radius")
    resolution = _metres(grid_resolution, "grid_resolution")
    n = _headings_argument(num_of_headings)
    if not _is_int(stopping_threshold) or stopping_threshold < 1:  # type: ignore[operator]
        raise InvalidRequestError(f"stopping_threshold is {shown(stopping_threshold)}; give a positive integer "
                                  "(Nav2 uses 5)")
    if date_generated is None:
        date_generated = datetime.date.today().isoformat()
    elif not isinstance(date_generated, str):
        raise InvalidTypeError(f"date_generated must be a string (YYYY-MM-DD), got {shown(date_generated)}")
    headings = lattice_headings(n)
    signed = [a if a <= math.pi else a - _TWO_PI for a in headings]  # Nav2's own angles, in (-pi, pi]
    quadrant = _quadrant_one_ends(headings, signed, radius, resolution, stopping_threshold)
    for start in range(n // 4 + 1):
        turns = {math.copysign(1.0, math.remainder(signed[e] - signed[start], _TWO_PI)) for _, _, e in quadrant[start]
                 if e != start}
        if turns != {-1.0, 1.0} and not (start in (0, n // 4) and turns):  # the axes get the other side by mirroring
            raise InvalidRequestError(
                f"Nav2's method finds no turn {'left' if 1.0 not in turns else 'right'} from heading "
                f"{math.degrees(headings[start]):.4g} deg with turning_radius {radius:g} m on a {resolution:g} m "
                "lattice: the cells are too coarse for the radius; give a finer grid_resolution")
    max_turn = _widest_gap(headings)
    groups: list[list[tuple[float, Primitive]]] = [[] for _ in headings]

    def add(start: int, end: int, poses: np.ndarray, lengths: tuple[float, float, float], left: bool,
            arc_radius: float, kind: str, cell: tuple[int, int]) -> None:
        poses = poses.copy()
        poses[:, :2] = np.round(poses[:, :2], 5) + 0.0  # + 0.0: no -0.0
        poses[:, 2] = np.mod(poses[:, 2], _TWO_PI)
        poses[poses[:, 2] >= _TWO_PI, 2] = 0.0
        poses[-1, 2] = headings[end]
        total, arc, straight = (round(v, 5) for v in lengths)
        primitive = Primitive(-1, start, end, poses, total, arc, straight, left, round(arc_radius, 5), kind, cell)
        groups[start].append((signed[end], primitive))

    # 1) the first quadrant's primitives and their mirror images, each computed anew at its own headings
    half, quarter = n // 2, n // 4
    for start in range(quarter + 1):
        for (i, j, end) in quadrant[start]:
            images = ((start, end, i, j), ((half - start) % n, (half - end) % n, -i, j),
                      ((-start) % n, (-end) % n, i, -j), ((start + half) % n, (end + half) % n, -i, -j))
            for image in dict.fromkeys(images):
                s, e, x, y = image
                arc = _plan_arc(signed[s], signed[e], (x * resolution, y * resolution), radius)
                assert arc is not None, image  # a mirror image of a valid path is valid
                # steps of about a cell (Nav2's), more where a cell would turn by more than a heading gap
                steps = math.ceil(arc.length / (arc.radius * max_turn) * (1 + 1e-9)) if arc.radius > 0 else 1
                poses = arc.sample(resolution, min_steps=steps)
                kind = "arc" if arc.radius > 0 else "straight"
                add(s, e, poses, (arc.length, arc.arc, arc.first + arc.last), arc.left, arc.radius, kind, (x, y))
    # 2) turns in place by one heading each way, about 10 degrees a step (Nav2's)
    if motion in ("diff", "omni"):
        for start in range(n):
            for end, sign in (((start + 1) % n, 1.0), ((start - 1) % n, -1.0)):
                gap = abs(float(_wrap(headings[end] - headings[start])))
                steps = max(1, int(round(math.degrees(gap) / 10)))
                yaws = headings[start] + sign * gap * np.arange(steps + 1) / steps
                poses = np.column_stack([np.zeros(steps + 1), np.zeros(steps + 1), yaws])
                add(start, end, poses, (0.0, 0.0, 0.0), sign > 0, 0.0, "turn_in_place", (0, 0))
    # 3) slides: the straight move of the heading 90 degrees to the left (right), at the start heading
    if motion == "omni":
        straight = {s: next(p for _, p in groups[s] if p.kind == "straight") for s in range(n)}
        for start in range(n):
            for other in ((start + quarter) % n, (start - quarter) % n):
                p = straight[other]
                poses = np.column_stack([p.poses[:, :2], np.full(len(p.poses), headings[start])])
                add(start, start, poses, (p.trajectory_length, 0.0, p.straight_length), True, 0.0, "sideways",
                    p.end_cell)
    # 4) Nav2's order: by start heading, then by end heading in (-pi, pi] (a stable sort); ids in that order
    ordered: list[list[Primitive]] = []
    ident = 0
    for group in groups:
        ordered.append([])
        for _, p in sorted(group, key=lambda item: item[0]):
            ordered[-1].append(Primitive(ident, p.start_heading, p.end_heading, p.poses, p.trajectory_length,
                                         p.arc_length, p.straight_length, p.left_turn, p.radius, p.kind,
                                         p.end_cell))
            ident += 1
    return ControlSet(motion, radius, resolution, headings, tuple(tuple(g) for g in ordered), date_generated,
                      (("stopping_threshold", stopping_threshold),))


def _quadrant_one_ends(headings: Sequence[float], signed: Sequence[float], radius: float, resolution: float,
                       stopping_threshold: int) -> dict[int, list[tuple[int, int, int]]]:
    """For each start heading in [0, 90] degrees, the end poses (i, j, end heading) of its primitives that end
    in the first quadrant, in the order they were found."""
    n = len(headings)
    near, rotation = 0.5 * resolution, 0.5 * _TWO_PI / n  # Nav2's "close": half a cell, half a heading bin
    # Nav2 starts at the length of the sharpest turn by the smallest heading gap. Where that is under
    # about 4 cells, the straight move it finds first (from 0 or 90 degrees) lies so near that every turn
    # passes its end within half a cell while still heading within half a bin of it, and none is kept:
    # so the first wave front lies no nearer than where a turn of the turning radius has left the
    # straight move's heading by half a bin, half a cell before its end.
    nav2_first = int(round(radius * float(np.diff(headings).min()) / resolution))
    first_wave = max(1, nav2_first, math.ceil((near + radius * math.sin(rotation)) / resolution - 1e-9))
    found: dict[int, list[tuple[int, int, int]]] = {}
    for start in range(n // 4 + 1):
        h0 = signed[start]
        change = {e: math.remainder(signed[e] - h0, _TWO_PI) for e in range(n)}
        within = [e for e in range(n) if abs(change[e]) <= math.pi / 2 + 1e-9]
        # nearest end heading first, the left one first between two as near (Nav2's order)
        targets = sorted(within, key=lambda e: (abs(change[e]), -change[e]))
        ends: list[tuple[float, float, float]] = []
        ends_array = np.empty((0, 3))
        found[start] = []
        idle, k = 0, first_wave
        while idle < stopping_threshold:
            idle += 1
            for i, j in _wave_front(k):
                point = (i * resolution, j * resolution)
                for e in targets:
                    arc = _plan_arc(h0, signed[e], point, radius)
                    if arc is None:
                        continue
                    if _is_distinct(arc.sample(0.1 * resolution), ends_array, near, rotation):
                        ends.append((point[0], point[1], signed[e]))
                        ends_array = np.array(ends)
                        found[start].append((i, j, e))
                        idle = 0
            k += 1
        # On a coarse lattice every turn to a neighbouring heading may pass the end of the straight move
        # (or of another primitive) and be pruned, though no primitive reaches that heading: the set would
        # not span. Keep the first turn to it found, as the wave fronts go (the axes get the other side
        # by mirroring).
        for e in ((start + 1) % n, (start - 1) % n):
            if e in {end for _, _, end in found[start]} or (start == 0 and e == n - 1) or (start == n // 4 and
                                                                                           e == start + 1):
                continue
            for wave in range(first_wave, k):
                first = next(((i, j) for i, j in _wave_front(wave)
                              if _plan_arc(h0, signed[e], (i * resolution, j * resolution), radius) is not None), None)
                if first is not None:
                    found[start].append((*first, e))
                    break
    return found
