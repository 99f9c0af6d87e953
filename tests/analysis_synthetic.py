"""Small synthetic bags for the analysis and replay tests, written with rosbags (no ROS graph).

``SyntheticRun`` is a made-up glider mission whose metrics follow from its definition by hand:
the glider runs north along leg 1 (0,0)->(L1,0) weaving east with amplitude A, then east along
leg 2 (L1,0)->(L1,L2) with a constant offset; it makes two triangular dives to ``depth_max``
with surface intervals between them; the navigation drifts east at ``drift`` m/s while
submerged and snaps back to the truth at the first GPS fix after each surfacing; a USV sits
still at ``usv_ne``. Lockstep stamps are multiples of each topic's period (truth/actuators/USV
10 Hz, nav 2 Hz, GPS and cross-track 1 Hz, acoustic 0.5 Hz), as the recorder writes them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from glider_msgs_py.frames import quaternion_enu_flu_from_ned
from glider_msgs_py.geodesy import Datum, ned_to_geodetic
from glider_msgs_py.topics import TOPICS

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
NS = 1_000_000_000


def _header(t_ns: int, frame: str):
    return T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](sec=t_ns // NS, nanosec=t_ns % NS),
                                    frame_id=frame)


def _v3(x=0.0, y=0.0, z=0.0):
    return T['geometry_msgs/msg/Vector3'](x=float(x), y=float(y), z=float(z))


def odometry(t_ns: int, ned, psi: float, frame='map', child='glider/base_link'):
    q = quaternion_enu_flu_from_ned(0.0, 0.0, psi)
    pose = T['geometry_msgs/msg/Pose'](
        position=T['geometry_msgs/msg/Point'](x=float(ned[1]), y=float(ned[0]), z=-float(ned[2])),
        orientation=T['geometry_msgs/msg/Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3]))
    return T['nav_msgs/msg/Odometry'](
        header=_header(t_ns, frame), child_frame_id=child,
        pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=np.zeros(36)),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](
            twist=T['geometry_msgs/msg/Twist'](linear=_v3(), angular=_v3()), covariance=np.zeros(36)))


def navsatfix(t_ns: int, ned, datum: Datum | None):
    st = T['sensor_msgs/msg/NavSatStatus'](status=-1 if ned is None else 0, service=1)
    lat = lon = alt = math.nan   # no fix: no position (convert.navsatfix_msg)
    if ned is not None:
        lat, lon, alt = (float(v) for v in ned_to_geodetic(np.asarray(ned, dtype=float), datum))
    return T['sensor_msgs/msg/NavSatFix'](header=_header(t_ns, 'glider/base_link'), status=st,
                                          latitude=lat, longitude=lon, altitude=alt,
                                          position_covariance=np.zeros(9), position_covariance_type=0)


def joint_state(t_ns: int, names, position, frame='glider/base_link'):
    return T['sensor_msgs/msg/JointState'](header=_header(t_ns, frame), name=list(names),
                                           position=np.asarray(position, dtype=float),
                                           velocity=np.zeros(0), effort=np.zeros(0))


def point_stamped(t_ns: int, x, y, z, frame='glider/path'):
    return T['geometry_msgs/msg/PointStamped'](header=_header(t_ns, frame),
                                               point=T['geometry_msgs/msg/Point'](x=float(x), y=float(y), z=float(z)))


def pose_fix(t_ns: int, ned, frame='map'):
    cov = np.zeros(36)
    pos = T['geometry_msgs/msg/Point'](x=0.0, y=0.0, z=0.0)
    if ned is None:
        cov[0] = -1.0
    else:
        pos = T['geometry_msgs/msg/Point'](x=float(ned[1]), y=float(ned[0]), z=-float(ned[2]))
        cov[0] = cov[7] = 4.0
    pose = T['geometry_msgs/msg/Pose'](position=pos, orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0))
    return T['geometry_msgs/msg/PoseWithCovarianceStamped'](
        header=_header(t_ns, frame), pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=cov))


def path_msg(t_ns: int, waypoints_ne):
    poses = [T['geometry_msgs/msg/PoseStamped'](
        header=_header(t_ns, 'map'),
        pose=T['geometry_msgs/msg/Pose'](position=T['geometry_msgs/msg/Point'](x=float(e), y=float(n), z=0.0),
                                         orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)))
             for n, e in waypoints_ne]
    return T['nav_msgs/msg/Path'](header=_header(t_ns, 'map'), poses=poses)


def diagnostics(t_ns: int, name: str, message: str, values: dict[str, str]):
    kv = [T['diagnostic_msgs/msg/KeyValue'](key=k, value=str(v)) for k, v in values.items()]
    st = T['diagnostic_msgs/msg/DiagnosticStatus'](level=0, name=name, message=message,
                                                   hardware_id='', values=kv)
    return T['diagnostic_msgs/msg/DiagnosticArray'](header=_header(t_ns, ''), status=[st])


class BagBuilder:
    """Collects (topic, type, t_ns, message) and writes them as a rosbag2 MCAP directory."""

    def __init__(self) -> None:
        self.items: list[tuple[int, str, str, object]] = []

    def add(self, key_or_topic: str, t_ns: int, msg, msgtype: str | None = None) -> None:
        spec = TOPICS.get(key_or_topic)
        topic = spec.name if spec else key_or_topic
        self.items.append((int(t_ns), topic, msgtype or spec.msg_type, msg))

    def write(self, path: Path, side_files: dict[str, str] | None = None) -> Path:
        w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        w.open()
        conns = {}
        for t, topic, msgtype, msg in sorted(self.items, key=lambda x: x[0]):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=TS)
            data = bytes(TS.serialize_cdr(msg, msgtype))
            # padded to 4 bytes, as DDS delivers CDR and a live run records it
            w.write(conns[topic], t, data + b'\0' * (-len(data) & 3))
        w.close()
        for name, text in (side_files or {}).items():
            (path / name).write_text(text)
        return path


@dataclass
class SyntheticRun:
    """The made-up mission (see the module docstring); distances m, speeds m/s, times s."""

    speed: float = 0.5
    leg1: float = 100.0
    leg2: float = 60.0
    weave: float = 4.0          # east amplitude on leg 1
    weave_period: float = 50.0
    offset2: float = 3.0        # constant cross-track (north of leg 2, i.e. left)
    depth_max: float = 20.0
    dives: tuple[tuple[float, float], ...] = ((10.0, 130.0), (150.0, 290.0))
    drift: float = 0.05         # navigation error growth east while submerged (m/s)
    fix_delay: float = 4.0      # GPS fix this long after reaching the surface
    usv_ne: tuple[float, float] = (50.0, -40.0)
    duration: float = 330.0
    datum: Datum = field(default_factory=lambda: Datum(59.9, 10.7))

    # --- the definition -----------------------------------------------------------------
    @property
    def t_switch(self) -> float:
        return self.leg1 / self.speed

    def truth_ne(self, t: float) -> np.ndarray:
        s = self.speed * t
        if s <= self.leg1:
            return np.array([s, self.weave * math.sin(2 * math.pi * t / self.weave_period)])
        return np.array([self.leg1 + self.offset2, min(s - self.leg1, self.leg2 + 30.0)])

    def depth(self, t: float) -> float:
        for a, b in self.dives:
            if a <= t <= b:
                m = 0.5 * (a + b)
                return self.depth_max * (1.0 - abs(t - m) / (m - a))
        return 0.0

    def heading(self, t: float) -> float:
        return 0.0 if self.speed * t <= self.leg1 else math.pi / 2

    def fix_times(self) -> list[float]:
        """Times (s) of the first GPS fix after each dive."""
        return [b + self.fix_delay for _, b in self.dives]

    def has_fix(self, t: float) -> bool:
        if t < self.dives[0][0]:
            return True
        for k, (_, b) in enumerate(self.dives):
            nxt = self.dives[k + 1][0] if k + 1 < len(self.dives) else math.inf
            if b + self.fix_delay - 1e-9 <= t < nxt:
                return True
        return False

    def nav_error_east(self, t: float) -> float:
        """East error of the navigation: grows while submerged until the next fix."""
        for k, (a, b) in enumerate(self.dives):
            fix = b + self.fix_delay
            if a <= t < fix:
                return self.drift * (t - a)
        return 0.0

    def m_b(self, t: float) -> float:
        """Net buoyancy: heavy while descending, light while ascending, trim at the surface."""
        for a, b in self.dives:
            m = 0.5 * (a + b)
            if a <= t < m:
                return 0.3
            if m <= t <= b:
                return -0.3
        return 0.0

    # --- the bag ------------------------------------------------------------------------
    def builder(self) -> BagBuilder:
        bb = BagBuilder()
        n10 = int(round(self.duration * 10))
        for i in range(n10 + 1):
            t_ns = i * NS // 10
            t = t_ns / NS
            ne = self.truth_ne(t)
            ned = [ne[0], ne[1], self.depth(t)]
            bb.add('glider_truth_odom', t_ns, odometry(t_ns, ned, self.heading(t)))
            bb.add('usv_truth_odom', t_ns, odometry(t_ns, [*self.usv_ne, 0.0], 0.0, child='usv/base_link'))
            bb.add('glider_actuator_state', t_ns, joint_state(
                t_ns, ['mass_shifter', 'mass_roller', 'buoyancy_pump'],
                [0.42 if self.m_b(t) > 0 else 0.38, 0.0, self.m_b(t)]))
            if i % 5 == 0:
                nav = [ne[0], ne[1] + self.nav_error_east(t), self.depth(t)]
                bb.add('glider_nav_odom', t_ns, odometry(t_ns, nav, self.heading(t)))
            if i % 10 == 0:
                fix = ned if self.has_fix(t) else None
                bb.add('glider_gps', t_ns, navsatfix(t_ns, fix, self.datum))
                leg = 1 if t < self.t_switch else 2
                bb.add('glider_cross_track', t_ns, point_stamped(t_ns, 0.0, 0.0, leg))
            if i % 20 == 0:
                rng = float(np.hypot(*(ne - np.array(self.usv_ne))))
                bb.add('usv_acoustic_fix', t_ns, pose_fix(t_ns, ned if (rng < 300 and i % 40 == 0) else None))
        bb.add('glider_path', 0, path_msg(0, self.waypoints()))
        ts = self.t_switch
        bb.add('diagnostics', int(ts * NS), diagnostics(int(ts * NS), 'guidance', 'waypoint 1 reached', {
            'event': 'transition', 'from': 'DIVING', 'to': 'DIVING', 'reason': 'waypoint 1 reached',
            'target': '2', 't_s': f'{ts:.3f}'}))
        for tf in self.fix_times():
            err = self.nav_error_east(tf - 1e-6)
            bb.add('diagnostics', int(tf * NS), diagnostics(int(tf * NS), 'dead_reckoning', 'surfacing fix', {
                'event': 'surfacing', 'dr_error_m': f'{err:.3f}', 't_s': f'{tf:.3f}'}))
        return bb

    def waypoints(self) -> list[tuple[float, float]]:
        return [(0.0, 0.0), (self.leg1, 0.0), (self.leg1, self.leg2)]

    def mission_yaml(self) -> str:
        return (f'datum: {{lat: {self.datum.lat_deg}, lon: {self.datum.lon_deg}}}\n'
                f'glider:\n  waypoints: {[list(w) for w in self.waypoints()]}\n'
                f'  navigation: {{method: slocum, model: ""}}\n  guidance: {{law: ilos}}\n')

    def write(self, path: Path, summary: str | None = None) -> Path:
        side = {'mission.yaml': self.mission_yaml()}
        if summary is not None:
            side['summary.json'] = summary
        return self.builder().write(path, side)
