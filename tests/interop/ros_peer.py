"""An independent ROS 2 peer for `stam ros`: Eclipse Cyclone DDS (the `cyclonedds` package), not
ros2-client. It publishes a map, TF and a walking person as a ROS 2 robot would, and checks over
DDS what a nav2 user relies on:

- beta arrives on the goal topic in frame `map`, 1.2-2 m behind the walking person;
- the composed A_E has the map's size;
- the path ends at beta;
- the costmap filter info names a mask topic on which a mask is published.

Usage (inside ../shared/tools/loopback-netns.sh, which keeps every packet on loopback):
    python3 tests/interop/ros_peer.py path/to/stam [domain]
Exit code 0 when every check holds; the reasons otherwise.
"""

import math
import subprocess
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float32, float64, int8, int32, sequence, uint8, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
class Path(IdlStruct, typename="nav_msgs::msg::dds_::Path_"):
    header: Header
    poses: sequence[PoseStamped]


@dataclass
class MapMetaData(IdlStruct, typename="nav_msgs::msg::dds_::MapMetaData_"):
    map_load_time: Time
    resolution: float32
    width: uint32
    height: uint32
    origin: Pose


@dataclass
class OccupancyGrid(IdlStruct, typename="nav_msgs::msg::dds_::OccupancyGrid_"):
    header: Header
    info: MapMetaData
    data: sequence[int8]


@dataclass
class Transform(IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3
    rotation: Quaternion


@dataclass
class TransformStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header
    child_frame_id: str
    transform: Transform


@dataclass
class TFMessage(IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
    transforms: sequence[TransformStamped]


@dataclass
class Person(IdlStruct, typename="people_msgs::msg::dds_::Person_"):
    name: str
    position: Point
    velocity: Point
    reliability: float64
    tagnames: sequence[str]
    tags: sequence[str]


@dataclass
class People(IdlStruct, typename="people_msgs::msg::dds_::People_"):
    header: Header
    people: sequence[Person]


@dataclass
class CostmapFilterInfo(IdlStruct, typename="nav2_msgs::msg::dds_::CostmapFilterInfo_"):
    header: Header
    type: uint8
    filter_mask_topic: str
    base: float32
    multiplier: float32


def stamp():
    t = time.time()
    return Time(sec=int(t), nanosec=int((t % 1) * 1e9))


def quaternion(yaw):
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def room(width, height, resolution):
    """A walled room with a pillar: 0 free, 100 occupied, row 0 at the bottom (ROS order)."""
    data = []
    for r in range(height):
        for c in range(width):
            wall = r in (0, height - 1) or c in (0, width - 1)
            pillar = 120 <= c < 130 and 20 <= r < 30
            data.append(100 if wall or pillar else 0)
    return OccupancyGrid(
        header=Header(stamp=stamp(), frame_id="map"),
        info=MapMetaData(
            map_load_time=stamp(),
            resolution=resolution,
            width=width,
            height=height,
            origin=Pose(position=Point(x=0.0, y=0.0, z=0.0), orientation=quaternion(0.0)),
        ),
        data=data,
    )


def main():
    stam = sys.argv[1]
    domain = int(sys.argv[2]) if len(sys.argv) > 2 else 61
    latched = Qos(
        Policy.Reliability.Reliable(duration(seconds=1)),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(1),
    )
    reliable = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.Volatile, Policy.History.KeepLast(10))
    node = subprocess.Popen(
        # --margin 0: beta is the fresh choice at every tick (stable goals would keep an earlier,
        # still admissible one on the band's soft edge).
        [stam, "ros", "worlds/apartment.ron", "--duration", "14", "--domain", str(domain), "--goal-topic", "/goal_pose", "--margin", "0"],
        stderr=subprocess.PIPE,
        text=True,
    )
    dp = DomainParticipant(domain)
    w = lambda name, ty, qos: DataWriter(dp, Topic(dp, name, ty), qos=qos)
    r = lambda name, ty, qos: DataReader(dp, Topic(dp, name, ty), qos=qos)
    map_w = w("rt/map", OccupancyGrid, latched)
    tf_static_w = w("rt/tf_static", TFMessage, latched)
    tf_w = w("rt/tf", TFMessage, reliable)
    people_w = w("rt/people", People, reliable)
    goal_r = r("rt/goal_pose", PoseStamped, reliable)
    path_r = r("rt/stam/follow_alice/path", Path, latched)
    composed_r = r("rt/stam/follow_alice/composed", OccupancyGrid, latched)
    info_r = r("rt/stam/costmap_filter_info", CostmapFilterInfo, latched)
    mask_r = r("rt/stam/keepout_mask", OccupancyGrid, latched)

    grid = room(200, 160, 0.05)  # 10 m x 8 m
    map_w.write(grid)

    def tf(parent, child, x, y, a):
        return TransformStamped(
            header=Header(stamp=stamp(), frame_id=parent),
            child_frame_id=child,
            transform=Transform(translation=Vector3(x=x, y=y, z=0.0), rotation=quaternion(a)),
        )

    tf_static_w.write(TFMessage(transforms=[tf("map", "odom", 0.5, 0.0, 0.0)]))
    goals, paths, composed, infos, masks = [], [], [], [], []
    t0 = time.time()
    person = (0.0, 0.0)
    while time.time() - t0 < 10.0:
        t = time.time() - t0
        # The robot stands at (1, 1) on the map (odom is 0.5 m east of map).
        tf_w.write(TFMessage(transforms=[tf("odom", "base_link", 0.5, 1.0, 0.0)]))
        # alice walks east along y = 4 at 0.4 m/s, from x = 3 to x = 6.2, then stands.
        x = 3.0 + 0.4 * min(t, 8.0)
        vx = 0.4 if t < 8.0 else 0.0
        person = (x, 4.0)
        people_w.write(
            People(
                header=Header(stamp=stamp(), frame_id="map"),
                people=[Person(name="alice", position=Point(x=x, y=4.0, z=0.0), velocity=Point(x=vx, y=0.0, z=0.0), reliability=1.0, tagnames=[], tags=[])],
            )
        )
        goals += goal_r.take(N=100)
        paths += path_r.take(N=100)
        composed += composed_r.take(N=10)
        infos += info_r.take(N=10)
        masks += mask_r.take(N=10)
        time.sleep(0.1)
    err = node.communicate(timeout=30)[1]
    failures = []
    if node.returncode != 0:
        failures.append(f"stam ros exited {node.returncode}: {err}")
    if not goals:
        failures.append("no goal on /goal_pose")
    else:
        g = goals[-1]
        d = math.hypot(g.pose.position.x - person[0], g.pose.position.y - person[1])
        if g.header.frame_id != "map":
            failures.append(f"goal in frame '{g.header.frame_id}'")
        if not 1.2 <= d <= 2.0:
            failures.append(f"goal {g.pose.position} is {d:.2f} m from alice at {person}")
        if g.pose.position.x >= person[0]:
            failures.append(f"goal {g.pose.position} is not behind alice at {person}")
        if paths:
            end = paths[-1].poses[-1].pose
            if math.hypot(end.position.x - g.pose.position.x, end.position.y - g.pose.position.y) > 1e-6:
                failures.append(f"the path ends at {end.position}, beta is {g.pose.position}")
            if abs(yaw(end.orientation) - yaw(g.pose.orientation)) > 1e-6:
                failures.append("the path's last pose does not face as beta")
        else:
            failures.append("no path")
    if not composed:
        failures.append("no composed A_E")
    elif (composed[-1].info.width, composed[-1].info.height) != (grid.info.width, grid.info.height):
        failures.append(f"A_E is {composed[-1].info.width} x {composed[-1].info.height}, the map 200 x 160")
    if not infos:
        failures.append("no costmap filter info")
    elif infos[-1].filter_mask_topic != "/stam/keepout_mask" or infos[-1].type != 0:
        failures.append(f"filter info {infos[-1]}")
    elif not masks or len(masks[-1].data) != len(grid.data):
        failures.append("no keepout mask of the map's size on the topic the filter info names")
    if failures:
        print("interop FAILED:\n  " + "\n  ".join(failures))
        sys.exit(1)
    g = goals[-1].pose.position
    print(
        f"interop ok: {len(goals)} goals, the last at ({g.x:.2f}, {g.y:.2f}), "
        f"{math.hypot(g.x - person[0], g.y - person[1]):.2f} m behind alice; A_E 200 x 160; "
        f"path of {len(paths[-1].poses)} poses ends at beta; mask on /stam/keepout_mask"
    )


if __name__ == "__main__":
    main()
