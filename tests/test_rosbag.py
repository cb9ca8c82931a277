"""ROS bags in and out: real bags written here by rosbags itself, read back by gridnav; plans read back by rosbags and mcap.

The input bags are written with the rosbags writers and message classes, as a
recorder would (map_server's publishing rule: the image's bottom row first),
so that gridnav's reader is checked against a writer it does not share code with.
"""

from __future__ import annotations

import array
import math
import shutil
from pathlib import Path
from types import SimpleNamespace as NS

import numpy as np
import pytest
import yaml

import gridnav
from gridnav.errors import InvalidRequestError, MapFormatError, MissingDependencyError
from gridnav.io.rosbag import bag_topics, load_bag_map, occupancy_grid_to_grid

from conftest import run_cli
from mapserver_oracle import map_server_trinary, read_pgm_p5

rosbags = pytest.importorskip("rosbags", reason="the ros extra is part of the test extra: pip install -e '.[test]'")
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer as Writer2  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402

ROS2 = get_typestore(Stores.ROS2_HUMBLE)
ROS1 = get_typestore(Stores.ROS1_NOETIC)
# Every way a bag reaches gridnav: rosbag2 folders of both storages, their bare storage files, ROS 1.
FORMATS = ["rosbag2-sqlite3-folder", "rosbag2-mcap-folder", "mcap-file", "db3-file", "ros1-bag"]

COSTMAP_META_MSG = """
builtin_interfaces/Time map_load_time
builtin_interfaces/Time update_time
string layer
float32 resolution
uint32 size_x
uint32 size_y
geometry_msgs/Pose origin
"""
COSTMAP_MSG = """
std_msgs/Header header
nav2_msgs/CostmapMetaData metadata
uint8[] data
"""
ROS2.register(get_types_from_msg(COSTMAP_META_MSG, "nav2_msgs/msg/CostmapMetaData"))
ROS2.register(get_types_from_msg(COSTMAP_MSG, "nav2_msgs/msg/Costmap"))


# ------------------------------------------------------------------------------------ writing input bags


def _time(store, ns):
    return store.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def _header(store, ns):
    T = store.types["std_msgs/msg/Header"]
    if store is ROS1:
        return T(seq=0, stamp=_time(store, ns), frame_id="map")
    return T(stamp=_time(store, ns), frame_id="map")


def _pose(store, x, y, q=(0.0, 0.0, 0.0, 1.0)):
    T = store.types
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
    )


def occupancy_message(store, data, width, height, resolution, origin, ns=0, q=(0.0, 0.0, 0.0, 1.0)):
    """A nav_msgs/OccupancyGrid of the store; ``data`` row-major, message row 0 first."""
    T = store.types
    info = T["nav_msgs/msg/MapMetaData"](map_load_time=_time(store, ns), resolution=resolution, width=width,
                                         height=height, origin=_pose(store, *origin, q=q))
    return T["nav_msgs/msg/OccupancyGrid"](header=_header(store, ns), info=info, data=np.asarray(data, dtype=np.int8))


def costmap_message(data, width, height, resolution, origin, ns=0):
    T = ROS2.types
    meta = T["nav2_msgs/msg/CostmapMetaData"](map_load_time=_time(ROS2, ns), update_time=_time(ROS2, ns), layer="master",
                                              resolution=resolution, size_x=width, size_y=height,
                                              origin=_pose(ROS2, *origin))
    return T["nav2_msgs/msg/Costmap"](header=_header(ROS2, ns), metadata=meta, data=np.asarray(data, dtype=np.uint8))


def record(folder: Path, fmt: str, messages, name: str = "run") -> Path:
    """Write ``messages`` [(topic, msgtype, build(store) -> message, t_ns)] as a bag of format ``fmt``; its path."""
    if fmt == "ros1-bag":
        path = folder / f"{name}.bag"
        with Writer1(path) as writer:
            connections = {}
            for topic, msgtype, build, t in messages:
                if topic not in connections:
                    connections[topic] = writer.add_connection(topic, msgtype, typestore=ROS1)
                writer.write(connections[topic], t, ROS1.serialize_ros1(build(ROS1), msgtype))
        return path
    storage = StoragePlugin.MCAP if "mcap" in fmt else StoragePlugin.SQLITE3
    bag = folder / name
    with Writer2(bag, version=9, storage_plugin=storage) as writer:
        connections = {}
        for topic, msgtype, build, t in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=ROS2)
            writer.write(connections[topic], t, ROS2.serialize_cdr(build(ROS2), msgtype))
    if fmt.endswith("-folder"):
        return bag
    (storage_file,) = [p for p in bag.iterdir() if p.suffix in (".mcap", ".db3")]
    path = folder / f"{name}{storage_file.suffix}"
    shutil.move(storage_file, path)
    shutil.rmtree(bag)
    return path


def map_server_values(yaml_path: Path) -> tuple[np.ndarray, dict]:
    """What map_server publishes for a trinary map, by the independent oracle: (values in image row order, yaml)."""
    doc = yaml.safe_load(yaml_path.read_text())
    free, occupied, unknown = map_server_trinary(read_pgm_p5(yaml_path.parent / doc["image"]), doc)
    values = np.where(occupied, 100, np.where(free, 0, -1)).astype(np.int8)
    return values, doc


# ------------------------------------------------------------------------------------ reading maps


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("name", ["turtlebot3_world/map.yaml", "nav2_depot/depot.yaml"])
def test_recorded_map_server_maps_read_cell_for_cell(ros_dir, tmp_path, fmt, name):
    yaml_path = ros_dir / name
    values, doc = map_server_values(yaml_path)
    height, width = values.shape
    data = values[::-1].ravel()  # map_server fills the message from the image's bottom row up
    ox, oy, _ = doc["origin"]
    bag = record(tmp_path, fmt, [("/map", "nav_msgs/msg/OccupancyGrid",
                                  lambda s: occupancy_message(s, data, width, height, doc["resolution"], (ox, oy)), 10**9)])
    reference = gridnav.load_map(yaml_path)
    for unknown in ("blocked", "free"):
        grid = gridnav.load_map(bag, topic="/map", unknown=unknown)
        expected = gridnav.load_map(yaml_path, unknown=unknown)
        np.testing.assert_array_equal(grid.blocked, expected.blocked)
        np.testing.assert_array_equal(grid.unknown, expected.unknown)
    np.testing.assert_array_equal(grid.unknown, values == -1)
    assert grid.resolution == reference.resolution == doc["resolution"]
    assert grid.origin == reference.origin == (ox, oy)
    assert grid.shape == reference.shape == (height, width)
    # The topic may be left out: the bag has one map topic.
    np.testing.assert_array_equal(load_bag_map(bag).blocked, reference.blocked)


# A hand-made map that no flip, transpose or mirror leaves unchanged. Message rows, bottom (row 0) first:
HAND_DATA = [
    [100, 0, 0, 0, 0],
    [100, 100, 0, -1, 0],
    [0, 0, 0, 0, 100],
]
# The same map as gridnav's grid, top row first (1 blocked, 0 free, U unknown).
HAND_GRID_TOP_FIRST = ["0000#", "##0U0", "#0000"]
HAND_RES, HAND_ORIGIN = 0.5, (1.0, -2.0)


@pytest.mark.parametrize("fmt", FORMATS)
def test_row_zero_of_the_message_is_the_bottom_of_the_map(tmp_path, fmt):
    data = np.array(HAND_DATA, dtype=np.int8).ravel()
    bag = record(tmp_path, fmt, [("/map", "nav_msgs/msg/OccupancyGrid",
                                  lambda s: occupancy_message(s, data, 5, 3, HAND_RES, HAND_ORIGIN), 1)])
    grid = gridnav.load_map(bag, topic="/map")
    assert grid.blocked.astype(int).tolist() == [[int(c in "#U") for c in row] for row in HAND_GRID_TOP_FIRST]
    assert grid.unknown.tolist() == [[c == "U" for c in row] for row in HAND_GRID_TOP_FIRST]
    # World points: the first cell of the data is the bottom-left one (x from 1.0, y from -2.0).
    assert grid.world_to_cell(1.25, -1.75) == (2, 0) and grid.blocked[2, 0]
    assert grid.world_to_cell(3.25, -0.75) == (0, 4) and grid.blocked[0, 4]
    assert grid.world_to_cell(2.75, -1.25) == (1, 3) and grid.unknown[1, 3]
    # And back: the grid written as a bag holds the same data, bottom row first.
    out = gridnav.io.rosbag.write_map_bag(grid, tmp_path / "back.mcap", stamp_ns=5)
    with AnyReader([out]) as reader:
        ((connection, _, raw),) = list(reader.messages())
        message = reader.deserialize(raw, connection.msgtype)
    assert (message.info.width, message.info.height) == (5, 3)
    assert message.data.reshape(3, 5).tolist() == HAND_DATA
    assert (message.info.origin.position.x, message.info.origin.position.y) == HAND_ORIGIN


def _one_blocked(col, width=4):
    data = np.zeros(width, dtype=np.int8)
    data[col] = 100
    return data


@pytest.mark.parametrize("fmt", ["mcap-file", "ros1-bag"])
def test_message_chosen_by_index_or_time(tmp_path, fmt):
    messages = [("/map", "nav_msgs/msg/OccupancyGrid",
                 (lambda s, c=c: occupancy_message(s, _one_blocked(c), 4, 1, 1.0, (0.0, 0.0))), (c + 1) * 10**9)
                for c in range(3)]
    messages.insert(1, ("/scan_like", "std_msgs/msg/String", lambda s: s.types["std_msgs/msg/String"](data="x"), 1))
    bag = record(tmp_path, fmt, messages)

    def blocked_col(**options):
        return int(np.flatnonzero(load_bag_map(bag, topic="/map", **options).blocked[0])[0])

    assert blocked_col() == 2  # the last by default
    assert blocked_col(index=0) == 0 and blocked_col(index=-2) == 1
    assert blocked_col(time_ns=2_500_000_000) == 1 and blocked_col(time_ns=2 * 10**9) == 1
    with pytest.raises(MapFormatError, match="no message at or before"):
        load_bag_map(bag, topic="/map", time_ns=10)
    with pytest.raises(InvalidRequestError, match=r"index 3 is outside the 3 messages of /map \(valid: -3..2\)"):
        load_bag_map(bag, topic="/map", index=3)
    with pytest.raises(InvalidRequestError, match="not both"):
        load_bag_map(bag, topic="/map", index=0, time_ns=0)
    assert [(t.topic, t.count) for t in bag_topics(bag)] == [("/map", 3), ("/scan_like", 1)]


def test_in_memory_messages_rclpy_shaped_and_rosbags_objects_read_alike():
    data = np.array(HAND_DATA, dtype=np.int8).ravel()
    origin = NS(position=NS(x=HAND_ORIGIN[0], y=HAND_ORIGIN[1], z=0.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0))
    # rclpy gives data as array.array('b') and the numbers as Python scalars.
    rclpy_like = NS(info=NS(width=5, height=3, resolution=HAND_RES, origin=origin), data=array.array("b", data.tolist()))
    as_list = NS(info=rclpy_like.info, data=data.tolist())
    rosbags_message = occupancy_message(ROS2, data, 5, 3, HAND_RES, HAND_ORIGIN)
    grids = [occupancy_grid_to_grid(m) for m in (rclpy_like, as_list, rosbags_message)]
    for grid in grids:
        assert grid.blocked.astype(int).tolist() == [[int(c in "#U") for c in row] for row in HAND_GRID_TOP_FIRST]
        assert grid.resolution == HAND_RES and grid.origin == HAND_ORIGIN


def _gradient_message(values):
    origin = NS(position=NS(x=0.0, y=0.0, z=0.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0))
    return NS(info=NS(width=len(values), height=1, resolution=0.1, origin=origin), data=list(values))


def test_default_rule_blocks_100_only_and_thresholds_follow_map_saver():
    values = list(range(-1, 101))
    v = np.array(values)
    grid = occupancy_grid_to_grid(_gradient_message(values), unknown="free")
    assert grid.blocked[0].tolist() == (v == 100).tolist()
    assert grid.unknown[0].tolist() == (v == -1).tolist()
    # map_saver, trinary: free at v <= 25, occupied at v >= 65, unknown between and at -1.
    grid = occupancy_grid_to_grid(_gradient_message(values), occupied_thresh=0.65, free_thresh=0.25, unknown="free")
    assert grid.blocked[0].tolist() == (v >= 65).tolist()
    assert grid.unknown[0].tolist() == ((v == -1) | ((v > 25) & (v < 65))).tolist()
    blocked = occupancy_grid_to_grid(_gradient_message(values), occupied_thresh=0.65, free_thresh=0.25).blocked[0]
    assert blocked.tolist() == ((v == -1) | (v > 25)).tolist()
    # One threshold given: map_saver's default for the other (0.65, 0.25).
    only = occupancy_grid_to_grid(_gradient_message(values), occupied_thresh=0.9, unknown="free")
    assert only.blocked[0].tolist() == (v >= 90).tolist()
    assert only.unknown[0].tolist() == ((v == -1) | ((v > 25) & (v < 90))).tolist()
    with pytest.raises(InvalidRequestError, match="free_thresh 0.7 must be smaller than occupied_thresh 0.65"):
        occupancy_grid_to_grid(_gradient_message(values), free_thresh=0.7)


def test_costmap_values_as_costs():
    values = [0, 10, 50, 98, 99, 100, -1]
    grid = occupancy_grid_to_grid(_gradient_message(values), costs=True, cost_weight=2.0, unknown="free")
    assert grid.blocked[0].tolist() == [False, False, False, False, True, True, False]
    free = ~grid.blocked[0]
    expected = [1.0, 1.2, 2.0, 2.96, None, None, 1.0]  # 1 + 2 * v / 100; unknown planned free costs 1
    assert np.allclose(grid.cost[0][free], [e for e, f in zip(expected, free) if f])
    plan = gridnav.plan(grid, (0, 0), (0, 3))
    assert plan.cost == pytest.approx(1.2 + 2.0 + 2.96)


@pytest.mark.parametrize("fmt", ["rosbag2-sqlite3-folder", "mcap-file"])
def test_nav2_costmap_topic_translated_by_nav2s_table(tmp_path, fmt):
    raw = np.array([0, 1, 126, 252, 253, 254, 255, 0], dtype=np.uint8)  # message row 0 (bottom) then row 1
    bag = record(tmp_path, fmt, [("/global_costmap/costmap_raw", "nav2_msgs/msg/Costmap",
                                  lambda s: costmap_message(raw, 4, 2, 0.05, (-1.0, 0.5)), 3)])
    grid = load_bag_map(bag, unknown="free", costs=True, cost_weight=1.0)
    # Nav2's costmap_2d publisher table: 0 -> 0, 1 -> 1, 126 -> 1 + 97*125//251 = 49, 252 -> 98, 253 -> 99, 254 -> 100, 255 -> -1.
    assert grid.blocked.astype(int).tolist() == [[1, 1, 0, 0], [0, 0, 0, 0]]
    assert grid.unknown.astype(int).tolist() == [[0, 0, 1, 0], [0, 0, 0, 0]]
    np.testing.assert_allclose(grid.cost[1], [1.0, 1.01, 1.49, 1.98])
    assert grid.resolution == 0.05 and grid.origin == (-1.0, 0.5)
    (record_,) = gridnav.io.rosbag.describe_bag(bag)
    assert record_ == {"topic": "/global_costmap/costmap_raw", "type": "nav2_msgs/msg/Costmap", "messages": 1,
                       "width": 4, "height": 2, "resolution": 0.05, "origin": [-1.0, 0.5]}


def test_bad_messages_are_map_format_errors():
    good = _gradient_message([0, 100])
    with pytest.raises(MapFormatError, match=r"data has 3 values but info.width x info.height is 2 x 1 = 2"):
        occupancy_grid_to_grid(NS(info=good.info, data=[0, 0, 0]))
    with pytest.raises(MapFormatError, match=r"values outside -1..100 \(the first, 101, at index 1\)"):
        occupancy_grid_to_grid(NS(info=good.info, data=[0, 101]))
    turned = NS(position=NS(x=0.0, y=0.0, z=0.0), orientation=NS(x=0.0, y=0.0, z=math.sin(0.25), w=math.cos(0.25)))
    with pytest.raises(MapFormatError, match=r"rotated \(yaw 0.5 rad"):
        occupancy_grid_to_grid(NS(info=NS(width=2, height=1, resolution=0.1, origin=turned), data=[0, 0]))
    with pytest.raises(MapFormatError, match="info.resolution must be metres per cell > 0"):
        occupancy_grid_to_grid(NS(info=NS(width=2, height=1, resolution=0.0, origin=good.info.origin), data=[0, 0]))
    with pytest.raises(MapFormatError, match="not a nav_msgs/OccupancyGrid"):
        occupancy_grid_to_grid(NS(data=[0]))
    # An unset quaternion (all zeros, ROS 1's default) is no rotation.
    unset = NS(position=NS(x=0.0, y=0.0, z=0.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=0.0))
    assert occupancy_grid_to_grid(NS(info=NS(width=2, height=1, resolution=0.1, origin=unset), data=[0, 100])).blocked.tolist() == [[False, True]]


# ------------------------------------------------------------------------------------ writing plans


def _test_grid():
    blocked = np.zeros((16, 24), dtype=bool)
    blocked[4:16, 8] = True
    blocked[0:12, 15] = True
    unknown = np.zeros_like(blocked)
    unknown[0:3, 18:24] = True
    return gridnav.Grid(blocked | unknown, resolution=0.1, origin=(-1.0, 2.0), unknown=unknown)


def _read_all(path: Path) -> dict:
    """topic -> (msgtype, timestamp, message) of a bag, read by rosbags."""
    out = {}
    with AnyReader([path]) as reader:
        for connection, timestamp, raw in reader.messages():
            out[connection.topic] = (connection.msgtype, timestamp, reader.deserialize(raw, connection.msgtype))
    return out


def _check_path_message(poses, waypoints):
    assert len(poses) == len(waypoints) > 2
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in poses])
    np.testing.assert_array_equal(xy, waypoints)
    assert all(p.pose.position.z == 0 for p in poses)
    q = np.array([[p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w] for p in poses])
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert not q[:, :2].any()
    heading = np.stack([q[:, 3] ** 2 - q[:, 2] ** 2, 2 * q[:, 2] * q[:, 3]], axis=1)  # (cos yaw, sin yaw)
    step = np.diff(waypoints, axis=0)
    # Each pose but the last faces the next waypoint; the last keeps the final segment's heading.
    np.testing.assert_allclose(np.sum(heading[:-1] * step, axis=1), np.linalg.norm(step, axis=1), atol=1e-12)
    np.testing.assert_allclose(heading[-1], heading[-2], atol=1e-12)


def _yaw(q) -> float:
    """The heading about z of a quaternion (x, y, z, w) read back from a file (x = y = 0 checked by the caller)."""
    return math.atan2(2 * q[2] * q[3], q[3] ** 2 - q[2] ** 2)


def _rule_yaws(points) -> list[float]:
    """The heading rule of docs/robot-maps.md, restated: a pose with a yaw keeps it; a polyline's waypoint faces the
    next waypoint that differs from it, the ones after the last move keep the heading before, a still path has 0."""
    points = [list(map(float, p)) for p in points]
    if points and len(points[0]) == 3:
        return [p[2] for p in points]
    yaws, yaw = [], 0.0
    for i, (x, y) in enumerate(points):
        ahead = [q for q in points[i + 1:] if q != [x, y]]
        if ahead:
            yaw = math.atan2(ahead[0][1] - y, ahead[0][0] - x)
        yaws.append(yaw)
    return yaws


def _same_heading(read, expected):
    difference = (np.asarray(read) - np.asarray(expected) + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(difference, 0.0, atol=1e-12)


def _bag_orientations(path):
    """Per pose of the /plan topic, (x, y) and the quaternion (x, y, z, w), read by rosbags' AnyReader."""
    (msgtype, _, message), = [v for t, v in _read_all(path).items() if t == "/plan"]
    assert msgtype == "nav_msgs/msg/Path" and message.header.frame_id == "map"
    return [((p.pose.position.x, p.pose.position.y),
             (p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w))
            for p in message.poses]


def _yaml_orientations(text):
    """The same from a nav_msgs/Path YAML document, read by PyYAML."""
    doc = yaml.safe_load(text)
    assert doc["header"]["frame_id"] == "map"
    return [((p["pose"]["position"]["x"], p["pose"]["position"]["y"]),
             tuple(p["pose"]["orientation"][k] for k in "xyzw")) for p in doc["poses"]]


def _check_heading_rule(read, points):
    assert [xy for xy, _ in read] == [tuple(float(v) for v in p[:2]) for p in points]
    q = np.array([o for _, o in read], dtype=float).reshape(-1, 4)
    assert not q[:, :2].any() and (q[:, 3] >= 0).all()
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    _same_heading([_yaw(o) for o in q], _rule_yaws(points))


# A polyline that turns back, stops twice at a point, and ends after a stop; one that never moves; a single point;
# poses with their own headings, reversing (facing +x while moving to -x) then turning; no path at all.
HEADING_CASES = {
    "polyline": [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.5], [-2.0, -1.0], [-3.0, -1.0], [-3.0, -1.0]],
    "still": [[2.0, 3.0], [2.0, 3.0]],
    "one point": [[0.5, -0.5]],
    "poses": [[0.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.5, 0.5, 2.5], [-1.5, 1.5, -3.0]],
    "empty": [],
}


@pytest.mark.parametrize("case", HEADING_CASES)
@pytest.mark.parametrize("suffix", [".mcap", ".db3", ".bag"])
def test_the_yaml_and_the_bag_follow_the_heading_rule(tmp_path, suffix, case):
    from gridnav.io.paths import format_path
    from gridnav.io.rosbag import write_plan_bag

    points = HEADING_CASES[case]
    grid = gridnav.Grid(np.zeros((4, 5), dtype=bool), resolution=1.0, origin=(-3.0, -1.0))
    from_bag = _bag_orientations(write_plan_bag(grid, points, tmp_path / f"plan{suffix}", stamp_ns=1))
    from_yaml = _yaml_orientations(format_path({"waypoints": points, "status": "FOUND", "length_m": 1.0}, ".yaml"))
    _check_heading_rule(from_bag, points)
    _check_heading_rule(from_yaml, points)
    assert from_bag == from_yaml  # one writer: the same numbers in both
    if case in ("still", "one point"):
        assert all(q == (0.0, 0.0, 0.0, 1.0) for _, q in from_yaml)


def test_a_plan_in_metres_writes_the_same_headings_to_its_yaml_and_its_bags(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    route = gridnav.WorldPlanner(_test_grid(), robot_radius_m=0.1).plan((1.25, 2.25), (-0.75, 2.25), simplify=True)
    assert route and len(route.waypoints) > 3
    from_yaml = _yaml_orientations(route.to_text(".yaml"))
    _check_heading_rule(from_yaml, route.waypoints.tolist())
    for suffix in (".mcap", ".db3", ".bag"):
        assert _bag_orientations(route.to_bag(tmp_path / f"plan{suffix}", stamp_ns=1)) == from_yaml
    with open(tmp_path / "plan.mcap", "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        (plan,) = [decoded for _, channel, _, decoded in reader.iter_decoded_messages() if channel.topic == "/plan"]
    assert [((p.pose.position.x, p.pose.position.y), (p.pose.orientation.x, p.pose.orientation.y,
             p.pose.orientation.z, p.pose.orientation.w)) for p in plan.poses] == from_yaml


def test_path_writers_refuse_what_is_not_a_path(tmp_path):
    from gridnav.io.paths import format_path
    from gridnav.io.rosbag import write_plan_bag

    grid = gridnav.Grid(np.zeros((2, 2), dtype=bool), resolution=1.0)
    for bad in ([[0.0, 0.0, 0.0, 0.0]], [[0.0, math.nan]], [[0.0], [1.0]], "path", [[0.0, 0.0], [1.0]]):
        with pytest.raises(InvalidRequestError, match=r"a path is \(N, 2\) waypoints x, y or \(N, 3\) poses"):
            write_plan_bag(grid, bad, tmp_path / "p.mcap")
        with pytest.raises(InvalidRequestError, match=r"a path is \(N, 2\) waypoints"):
            format_path({"waypoints": bad, "status": "FOUND", "length_m": 1.0}, ".yaml")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix", [".mcap", ".db3", ".bag"])
def test_plan_written_to_a_bag_reads_back_with_rosbags(tmp_path, suffix):
    grid = _test_grid()
    robot = gridnav.WorldPlanner(grid, robot_radius_m=0.1)
    route = robot.plan((1.25, 2.25), (-0.75, 2.25), trace=True, simplify=True)
    dx, dy = route.waypoints[-1] - route.waypoints[-2]
    assert route and not (dy == 0 and dx > 0)  # the last segment's heading is not yaw 0, so the last pose's is checked
    stamp = 1_765_000_000_123_456_789
    path = route.to_bag(tmp_path / f"plan{suffix}", search=True, stamp_ns=stamp)
    assert path == tmp_path / f"plan{suffix}" and sorted(p.name for p in tmp_path.iterdir()) == [f"plan{suffix}"]
    topics = _read_all(path)
    assert {t: v[0] for t, v in topics.items()} == {
        "/map": "nav_msgs/msg/OccupancyGrid", "/plan": "nav_msgs/msg/Path", "/search": "nav_msgs/msg/OccupancyGrid"}
    for msgtype, timestamp, message in topics.values():
        assert timestamp == stamp
        assert message.header.frame_id == "map"
        assert (message.header.stamp.sec, message.header.stamp.nanosec) == (1_765_000_000, 123_456_789)
    plan = topics["/plan"][2]
    assert all(p.header.frame_id == "map" for p in plan.poses)
    _check_path_message(plan.poses, route.waypoints)

    rows, cols = grid.shape
    m = topics["/map"][2]
    assert (m.info.width, m.info.height, m.info.origin.position.x, m.info.origin.position.y) == (cols, rows, -1.0, 2.0)
    assert m.info.resolution == pytest.approx(0.1, rel=1e-7)
    expected = np.where(grid.unknown, -1, np.where(grid.blocked, 100, 0))
    np.testing.assert_array_equal(m.data.reshape(rows, cols)[::-1], expected)

    trace = route.result.trace
    searched = np.zeros(grid.shape, dtype=int)
    searched[trace.reached] = 50
    searched[trace.order[:, 0], trace.order[:, 1]] = 100
    assert (searched == 100).sum() == route.result.expanded
    np.testing.assert_array_equal(topics["/search"][2].data.reshape(rows, cols)[::-1], searched)


def test_mcap_plan_reads_back_with_the_mcap_library(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    route = gridnav.WorldPlanner(_test_grid(), robot_radius_m=0.1).plan((-0.75, 2.25), (1.25, 2.25))
    path = route.to_bag(tmp_path / "plan.mcap", stamp_ns=7, inflated=True)
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        seen = {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert (schema.encoding, channel.message_encoding, message.log_time) == ("ros2msg", "cdr", 7)
            seen[channel.topic] = (schema.name, decoded)
    assert {t: s for t, (s, _) in seen.items()} == {"/map": "nav_msgs/msg/OccupancyGrid", "/plan": "nav_msgs/msg/Path"}
    plan = seen["/plan"][1]
    assert plan.header.frame_id == "map"
    _check_path_message(plan.poses, route.waypoints)
    grid = seen["/map"][1]
    rows, cols = route.grid.shape
    # inflated=True: the map is the grid the plan was made on.
    np.testing.assert_array_equal(np.array(grid.data).reshape(rows, cols)[::-1] == 100, route.grid.blocked & ~route.map.unknown)


def test_plan_bag_replaces_a_file_and_refuses_other_suffixes(tmp_path):
    route = gridnav.WorldPlanner(_test_grid(), robot_radius_m=0.1).plan((-0.75, 2.25), (1.25, 2.25))
    target = tmp_path / "plan.mcap"
    target.write_text("old")
    route.to_bag(target, stamp_ns=1)
    assert target.read_bytes()[:5] == b"\x89MCAP" and sorted(p.name for p in tmp_path.iterdir()) == ["plan.mcap"]
    with pytest.raises(InvalidRequestError, match=r"cannot write a bag as 'plan.zip'; use one of .mcap"):
        route.to_bag(tmp_path / "plan.zip")
    with pytest.raises(InvalidRequestError, match="search=True needs a plan made with trace=True"):
        route.to_bag(tmp_path / "plan2.mcap", search=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.mcap"]


def test_import_gridnav_loads_the_bag_code_only_when_a_bag_is_read(tmp_path):
    import subprocess
    import sys

    grid = gridnav.Grid(np.eye(3, dtype=bool), resolution=0.5, origin=(1.0, 2.0))
    bag = gridnav.io.rosbag.write_map_bag(grid, tmp_path / "m.mcap", stamp_ns=1)
    code = ("import sys, gridnav\n"
            "before = [m for m in ('gridnav.io.rosbag', 'rosbags', 'mcap') if m in sys.modules]\n"
            f"grid = gridnav.load_map({str(bag)!r})\n"
            "print(before, 'gridnav.io.rosbag' in sys.modules, grid.blocked.astype(int).tolist(), grid.origin)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split("\n")[0] == "[] True [[1, 0, 0], [0, 1, 0], [0, 0, 1]] (1.0, 2.0)"


def test_missing_extra_names_the_install_command(monkeypatch, tmp_path, capsys):
    import sys

    for name in [m for m in sys.modules if m == "rosbags" or m.startswith("rosbags.")]:
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'gridnav\[ros\]'"):
        load_bag_map(tmp_path / "run.mcap")
    code, out, err = run_cli(["plan", tmp_path / "run.mcap", "--start-xy", "0,0", "--goal-xy", "1,1",
                              "--robot-radius", "0"], capsys)
    assert code == 2 and err.count("\n") == 1 and "pip install 'gridnav[ros]'" in err


# ------------------------------------------------------------------------------------ the command line


def _turtlebot_bag(ros_dir, folder, fmt="mcap-file"):
    values, doc = map_server_values(ros_dir / "turtlebot3_world" / "map.yaml")
    height, width = values.shape
    ox, oy, _ = doc["origin"]
    scan = ("/chatter", "std_msgs/msg/String", lambda s: s.types["std_msgs/msg/String"](data="hello"), 2)
    return record(folder, fmt, [("/map", "nav_msgs/msg/OccupancyGrid",
                                 lambda s: occupancy_message(s, values[::-1].ravel(), width, height, doc["resolution"],
                                                             (ox, oy)), 1), scan])


PLAN_ARGS = ["--start-xy=-2,-0.5", "--goal-xy", "1.5,0.5", "--robot-radius", "0.2"]


def test_cli_plans_from_a_bag_and_writes_mcap(ros_dir, tmp_path, capsys):
    import json

    bag = _turtlebot_bag(ros_dir, tmp_path)
    out = tmp_path / "plan.mcap"
    code, stdout, err = run_cli(["plan", bag, "--topic", "/map", *PLAN_ARGS, "--out", out, "--include-search", "--json"], capsys)
    assert (code, err) == (0, "")
    record_ = json.loads(stdout)
    # The same plan as on the map_server files themselves.
    yaml_route = gridnav.plan_world(ros_dir / "turtlebot3_world" / "map.yaml", (-2.0, -0.5), (1.5, 0.5), robot_radius_m=0.2)
    assert record_["waypoints"] == yaml_route.waypoints.tolist()
    topics = _read_all(out)
    xy = [[p.pose.position.x, p.pose.position.y] for p in topics["/plan"][2].poses]
    assert xy == record_["waypoints"]
    assert int((topics["/search"][2].data == 100).sum()) == record_["expanded"]

    code, stdout, err = run_cli(["info", out, "--json"], capsys)
    assert code == 0
    listed = json.loads(stdout)["topics"]
    assert [(t["topic"], t["type"], t["messages"]) for t in listed] == [
        ("/map", "nav_msgs/msg/OccupancyGrid", 1), ("/plan", "nav_msgs/msg/Path", 1), ("/search", "nav_msgs/msg/OccupancyGrid", 1)]
    assert (listed[0]["width"], listed[0]["height"], listed[0]["resolution"], listed[0]["origin"]) == (384, 384, 0.05, [-10.0, -10.0])
    code, stdout, _ = run_cli(["info", bag], capsys)
    lines = [" ".join(line.split()) for line in stdout.splitlines()]
    assert code == 0 and lines[1:] == ["topic /chatter std_msgs/msg/String 1 message",
                                       "topic /map nav_msgs/msg/OccupancyGrid 1 message 384x384 cells 0.05 m/cell origin -10,-10"]
    code, stdout, err = run_cli(["info", bag, "--unknown", "free"], capsys)  # a list of topics reads no map
    assert code == 2 and stdout == "" and "give --topic T to read that map with it" in err
    code, stdout, _ = run_cli(["info", bag, "--topic", "/map", "--json"], capsys)
    facts = json.loads(stdout)
    reference = gridnav.load_map(ros_dir / "turtlebot3_world" / "map.yaml")
    assert (facts["rows"], facts["free"], facts["unknown"], facts["topic"]) == (384, reference.free_count, int(reference.unknown.sum()), "/map")
    png = tmp_path / "plan.png"
    code, _, err = run_cli(["info", out, "--plot", png], capsys)
    assert (code, err) == (0, "") and png.read_bytes()[:4] == b"\x89PNG"


def _truncated(path: Path) -> Path:
    cut = path.with_name("cut" + path.suffix)
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    return cut


BAD_INPUTS = {
    "no such topic": (lambda b: (b, "/scan"), "the bag has no topic '/scan'; its topics: /chatter (std_msgs/msg/String), /map (nav_msgs/msg/OccupancyGrid)"),
    "topic of another type": (lambda b: (b, "/chatter"), "topic '/chatter' holds std_msgs/msg/String, not nav_msgs/msg/OccupancyGrid"),
    "truncated bag": (lambda b: (_truncated(b), "/map"), "cannot read"),
}


@pytest.mark.parametrize("fmt", ["mcap-file", "db3-file", "ros1-bag"])
@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_cli_bad_bags_one_line_exit_2_no_file(ros_dir, tmp_path, capsys, fmt, case):
    bag = _turtlebot_bag(ros_dir, tmp_path, fmt)
    make, message = BAD_INPUTS[case]
    path, topic = make(bag)
    before = sorted(p.name for p in tmp_path.iterdir())
    for command in (["plan", path, "--topic", topic, *PLAN_ARGS, "--out", tmp_path / "plan.mcap"],
                    ["info", path, "--topic", topic]):
        code, out, err = run_cli(command, capsys)
        assert code == 2, (command, err)
        assert err.startswith("gridnav: error: ") and err.count("\n") == 1 and message in err, err
        assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_cli_data_that_does_not_fill_the_map(tmp_path, capsys):
    bag = record(tmp_path, "mcap-file", [("/map", "nav_msgs/msg/OccupancyGrid",
                                          lambda s: occupancy_message(s, np.zeros(11), 4, 3, 0.1, (0.0, 0.0)), 1)])
    code, _, err = run_cli(["plan", bag, "--topic", "/map", "--start-xy", "0.05,0.05", "--goal-xy", "0.35,0.05",
                            "--robot-radius", "0", "--out", tmp_path / "plan.mcap"], capsys)
    assert code == 2 and err.count("\n") == 1
    assert "/map[0]: data has 11 values but info.width x info.height is 4 x 3 = 12" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]


def test_cli_bag_out_needs_metres_and_bag_flags_need_a_bag(tmp_path, capsys):
    bag = record(tmp_path, "mcap-file", [("/map", "nav_msgs/msg/OccupancyGrid",
                                          lambda s: occupancy_message(s, np.zeros(12), 4, 3, 0.1, (0.0, 0.0)), 1)])
    code, _, err = run_cli(["plan", bag, "--start", "0,0", "--goal", "2,3", "--out", tmp_path / "p.mcap"], capsys)
    assert code == 2 and "a bag holds a plan in metres" in err and err.count("\n") == 1
    code, _, err = run_cli(["plan", bag, "--start-xy", "0.05,0.05", "--goal-xy", "0.35,0.05", "--robot-radius", "0",
                            "--include-search"], capsys)
    assert code == 2 and "--include-search and --inflated-map apply to a bag --out" in err
    code, out, _ = run_cli(["plan", bag, "--start", "0,0", "--goal", "2,3"], capsys)  # cells on a bag's map
    assert code == 0 and "FOUND" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]


def test_cli_index_chooses_the_message(tmp_path, capsys):
    import json

    messages = [("/map", "nav_msgs/msg/OccupancyGrid",
                 (lambda s, c=c: occupancy_message(s, _one_blocked(c, 6) if c else np.zeros(6), 6, 1, 0.5, (0.0, 0.0))),
                 (c + 1) * 10**9) for c in range(3)]
    bag = record(tmp_path, "rosbag2-sqlite3-folder", messages)
    free = []
    for index in ("0", "-1"):
        code, out, err = run_cli(["info", bag, "--topic", "/map", "--message", index, "--json"], capsys)
        assert code == 0, err
        free.append(json.loads(out)["free"])
    assert free == [6, 5]
    code, out, _ = run_cli(["plan", bag, "--message", "0", "--start-xy", "0.25,0.25", "--goal-xy", "2.75,0.25",
                            "--robot-radius", "0"], capsys)
    assert code == 0
    code, _, err = run_cli(["plan", bag, "--start-xy", "0.25,0.25", "--goal-xy", "2.75,0.25", "--robot-radius", "0"], capsys)
    assert code == 3  # the last map has a wall at x = 1..1.5
    code, _, err = run_cli(["info", bag, "--topic", "/map", "--message", "3"], capsys)
    assert code == 2 and "index 3 is outside the 3 messages of /map (valid: -3..2)" in err and err.count("\n") == 1


def test_bad_options_fail_before_the_bag_is_read(tmp_path):
    missing = tmp_path / "absent.mcap"
    with pytest.raises(gridnav.UnknownOptionError, match="unknown policy 'maybe'"):
        load_bag_map(missing, unknown="maybe")
    with pytest.raises(InvalidRequestError, match="free_thresh does not apply with costs=True"):
        load_bag_map(missing, costs=True, free_thresh=0.2)
    with pytest.raises(InvalidRequestError, match="occupied_thresh must be a number in"):
        load_bag_map(missing, occupied_thresh=1.5)
    with pytest.raises(MapFormatError, match="no such file or folder"):
        load_bag_map(missing)
    with pytest.raises(MapFormatError, match=r"options \['treshold'\] do not apply to bags"):
        gridnav.load_map(missing, treshold=1)


# Random maps, every value the message may hold, through a bag written by rosbags and back.
from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=25)
@given(st.integers(1, 7), st.integers(1, 7), st.data(), st.sampled_from(["mcap-file", "ros1-bag", "db3-file"]))
def test_random_grids_read_as_the_flip_of_the_data(rows, cols, data, fmt):
    import tempfile

    values = np.array(data.draw(st.lists(st.integers(-1, 100), min_size=rows * cols, max_size=rows * cols)), dtype=np.int8)
    with tempfile.TemporaryDirectory() as folder:
        bag = record(Path(folder), fmt, [("/map", "nav_msgs/msg/OccupancyGrid",
                                          lambda s: occupancy_message(s, values, cols, rows, 0.25, (3.0, -1.5)), 1)])
        grid = load_bag_map(bag, unknown="free")
        back = gridnav.io.rosbag.write_map_bag(grid, Path(folder) / "back.mcap", stamp_ns=1)
        again = load_bag_map(back, unknown="free")
    expected = values.reshape(rows, cols)[::-1]  # message row 0 is the bottom: grid row 0 is the message's last row
    np.testing.assert_array_equal(grid.blocked, expected == 100)
    np.testing.assert_array_equal(grid.unknown, expected == -1)
    np.testing.assert_array_equal(again.blocked, grid.blocked)
    np.testing.assert_array_equal(again.unknown, grid.unknown)
    assert (grid.resolution, grid.origin) == (again.resolution, again.origin) == (0.25, (3.0, -1.5))


def test_a_plan_without_a_path_writes_an_empty_path(tmp_path):
    blocked = np.zeros((3, 5), dtype=bool)
    blocked[:, 2] = True
    route = gridnav.WorldPlanner(gridnav.Grid(blocked, resolution=1.0), robot_radius_m=0).plan((0.5, 0.5), (4.5, 0.5))
    assert route.status.value == "NO_PATH"
    topics = _read_all(route.to_bag(tmp_path / "none.bag", stamp_ns=1))
    assert topics["/plan"][2].poses == [] and topics["/plan"][2].header.frame_id == "map"
    assert topics["/map"][2].data.reshape(3, 5)[::-1].tolist() == np.where(blocked, 100, 0).tolist()


# ------------------------------------------------------------------------------------ main's file rules on bags


def _small_bag(folder, fmt="mcap-file", name="run"):
    return record(folder, fmt, [("/map", "nav_msgs/msg/OccupancyGrid",
                                 lambda s: occupancy_message(s, np.zeros(12), 4, 3, 0.1, (0.0, 0.0)), 1)], name)


@pytest.mark.parametrize("special", ["fifo", "zero"])
def test_a_bag_name_that_is_not_a_regular_file_is_refused_without_opening_it(tmp_path, capsys, special):
    import os

    path = tmp_path / "run.mcap"
    if special == "fifo":
        os.mkfifo(path)  # opening it for reading would wait for a writer forever
    else:
        path.symlink_to("/dev/zero")  # would be read without end
    with pytest.raises(MapFormatError, match="not a regular file"):
        gridnav.load_map(path)
    code, _, err = run_cli(["info", path], capsys)
    assert code == 2 and err.count("\n") == 1 and "not a regular file" in err


def test_load_map_takes_a_rosbag2_folder_and_refuses_resolution_for_a_bag(tmp_path):
    folder = _small_bag(tmp_path, "rosbag2-sqlite3-folder")
    assert folder.is_dir() and gridnav.load_map(folder).shape == (3, 4)
    for bag in (folder, _small_bag(tmp_path, name="file")):
        with pytest.raises(InvalidRequestError, match="sets its own resolution"):
            gridnav.load_map(bag, resolution=0.5)
    (tmp_path / "plain").mkdir()
    with pytest.raises(MapFormatError, match="is a directory"):
        gridnav.load_map(tmp_path / "plain")  # a folder, but not a bag: no metadata.yaml


def test_cli_bag_out_follows_the_output_rules(tmp_path, capsys):
    import os

    bag = _small_bag(tmp_path)
    before = bag.read_bytes()
    args = ["--start-xy", "0.05,0.05", "--goal-xy", "0.35,0.05", "--robot-radius", "0"]
    code, _, err = run_cli(["plan", bag, *args, "--out", bag], capsys)
    assert code == 2 and "is the input" in err and err.count("\n") == 1 and bag.read_bytes() == before
    # Through a symlink: the file it points to is replaced, the link stays a link; no temporary is left.
    (tmp_path / "real.bag").write_bytes(b"old")
    (tmp_path / "link.bag").symlink_to("real.bag")
    code, _, err = run_cli(["plan", bag, *args, "--out", tmp_path / "link.bag"], capsys)
    assert (code, err) == (0, "") and os.path.islink(tmp_path / "link.bag")
    assert [t.topic for t in bag_topics(tmp_path / "real.bag")] == ["/map", "/plan"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.bag", "real.bag", "run.mcap"]
    code, _, err = run_cli(["info", bag, "--plot", tmp_path / "figure.bmp"], capsys)
    assert code == 2 and "--plot" in err and err.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.bag", "real.bag", "run.mcap"]
    code, out, err = run_cli(["info", bag, "--topic", "/map", "--resolution", "1"], capsys)
    assert code == 2 and "sets its own resolution" in err
