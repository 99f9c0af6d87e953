"""The live view: the Foxglove bridge binds to 127.0.0.1, advertises the graph's topics with
their ros2msg schemas, forwards raw CDR stamped in sim time, and derives /tf and the plot
topics; the layout file is current and names only topics that exist.

A small WebSocket client (stdlib sockets, RFC 6455 framing, Foxglove's JSON/binary ops) talks
to the bridge on loopback.
"""
import base64
import json
import math
import os
import socket
import struct
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from analysis_synthetic import TS, odometry, path_msg, point_stamped
from glider_msgs_py import convert, foxglove_layout
from glider_msgs_py.foxglove_view import (GLIDER_STATE, GLIDER_TRUTH_FIX, TF, LiveView,
                                          LiveViewParams)
from glider_msgs_py.geodesy import Datum, geodetic_to_ned
from glider_msgs_py.topics import BY_NAME

REPO = Path(__file__).resolve().parents[1]
NS = 10 ** 9
GPS_TOPIC = '/glider/gps/fix'


class FoxgloveClient:
    """Just enough of a Foxglove WebSocket client: advertise, subscribe, message data, time."""

    def __init__(self, port: int, wanted: set[str]) -> None:
        self.sock = socket.create_connection(('127.0.0.1', port), timeout=10)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f'GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n'
                           f'Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n'
                           f'Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n').encode())
        head = b''
        while b'\r\n\r\n' not in head:
            head += self.sock.recv(1)
        assert head.startswith(b'HTTP/1.1 101'), head
        self.wanted = wanted
        self.channels: dict[int, dict] = {}
        self.subscribed: dict[int, str] = {}
        self.messages: dict[str, list[tuple[int, bytes]]] = {}
        self.times: list[int] = []
        self.server_info: dict | None = None
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _recv_exact(self, n: int) -> bytes:
        buf = b''
        while len(buf) < n:
            chunk = self.sock.recv(n - len(buf))
            if not chunk:
                raise ConnectionError('closed')
            buf += chunk
        return buf

    def _frame(self) -> tuple[int, bytes]:
        b0, b1 = self._recv_exact(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack('>H', self._recv_exact(2))[0]
        elif n == 127:
            n = struct.unpack('>Q', self._recv_exact(8))[0]
        return b0 & 0x0F, self._recv_exact(n)

    def send_json(self, obj: dict) -> None:
        payload = json.dumps(obj).encode()
        mask = os.urandom(4)
        head = bytes([0x81])
        n = len(payload)
        head += bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + struct.pack('>H', n)
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def _run(self) -> None:
        next_sub = 1
        pending: list[tuple[float, dict]] = []
        self.sock.settimeout(0.1)
        while not self.stop:
            # subscribe a moment after the advertisement: a subscription that arrives while the
            # server is still registering the channel for this client is refused
            due = [sub for t, sub in pending if time.monotonic() - t > 0.2]
            if due:
                pending = [(t, sub) for t, sub in pending if sub not in due]
                self.send_json({'op': 'subscribe', 'subscriptions': due})
                for sub in due:
                    self.subscribed[sub['id']] = self.channels[sub['channelId']]['topic']
            try:
                opcode, data = self._frame()
            except (socket.timeout, TimeoutError):
                continue
            except (ConnectionError, OSError):
                return
            if opcode == 1:
                msg = json.loads(data)
                if msg['op'] == 'serverInfo':
                    self.server_info = msg
                elif msg['op'] == 'advertise':
                    for ch in msg['channels']:
                        self.channels[ch['id']] = ch
                        if ch['topic'] in self.wanted:
                            pending.append((time.monotonic(), {'id': next_sub, 'channelId': ch['id']}))
                            next_sub += 1
            elif opcode == 2 and data[0] == 1:      # message data: sub id, log time, payload
                sub, t = struct.unpack_from('<IQ', data, 1)
                self.messages.setdefault(self.subscribed[sub], []).append((t, data[13:]))
            elif opcode == 2 and data[0] == 2:      # time
                self.times.append(struct.unpack_from('<Q', data, 1)[0])

    def topics(self) -> dict[str, dict]:
        return {ch['topic']: ch for ch in list(self.channels.values())}

    def close(self) -> None:
        self.stop = True
        self.thread.join(timeout=5)
        self.sock.close()


def _listening_addresses(port: int) -> list[str]:
    """Local addresses of the LISTEN sockets on ``port`` (from /proc/net/tcp and tcp6)."""
    out = []
    for table in ('/proc/net/tcp', '/proc/net/tcp6'):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            addr, p = local.split(':')
            if int(p, 16) == port and state == '0A':
                out.append(socket.inet_ntoa(struct.pack('<I', int(addr, 16))) if len(addr) == 8 else addr)
    return out


def _spin_until(ex, cond, timeout=20.0):
    deadline = time.monotonic() + timeout
    while not cond() and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
    return cond()


def test_bridge_binds_loopback_advertises_and_forwards_in_sim_time(ros_context):
    from glider_msgs_py.clock_node import ClockOwner
    from glider_msgs_py.foxglove_bridge_node import FoxgloveBridgeNode
    from glider_msgs_py.lockstep import LockstepNode
    from nav_msgs.msg import Odometry

    class Plant(LockstepNode):
        def __init__(self, **kw):
            super().__init__('glider_plant', **kw)
            self.add_output('glider_truth_odom')
            self.add_output('glider_gps', rate_hz=1.0)   # submerged: no fix
            self.add_step(10.0, self.step, [], ['glider_truth_odom', 'glider_gps'])

        def step(self, t, inputs):
            m = Odometry()
            m.pose.pose.position.x = t / NS          # east 1 m/s
            m.pose.pose.position.z = -2.0            # 2 m deep
            m.pose.pose.orientation.w = 1.0          # yaw 0 = heading east
            out = {'glider_truth_odom': m}
            if self.due('glider_gps', t):
                out['glider_gps'] = convert.navsatfix_msg(None, Datum(59.9, 10.7))
            return out

    bridge = FoxgloveBridgeNode(context=ros_context, parameter_overrides=[Parameter('port', value=0)])
    plant = Plant(context=ros_context)
    ex = EventsExecutor(context=ros_context)
    for n in (bridge, plant):
        ex.add_node(n)
    client = None
    try:
        assert bridge.host == '127.0.0.1'
        assert _listening_addresses(bridge.port) == ['127.0.0.1']
        client = FoxgloveClient(bridge.port, {'/glider/truth/odom', TF, GLIDER_STATE, GPS_TOPIC})
        assert _spin_until(ex, lambda: len(client.subscribed) == 4), client.topics().keys()
        ch = client.topics()['/glider/truth/odom']
        assert ch['encoding'] == 'cdr' and ch['schemaEncoding'] == 'ros2msg'
        assert ch['schemaName'] == 'nav_msgs/msg/Odometry' and 'MSG: std_msgs/Header' in ch['schema']
        assert {'/clock', '/diagnostics', '/glider/guidance/path', TF, GLIDER_TRUTH_FIX} <= set(client.topics())
        assert 'time' in client.server_info['capabilities']

        clock = ClockOwner(context=ros_context, parameter_overrides=[
            Parameter('duration_s', value=3.0), Parameter('rtf', value=3.0),
            Parameter('expected_nodes', value=['glider_plant', 'foxglove_bridge'])])
        ex.add_node(clock)
        assert _spin_until(ex, lambda: clock.finished or clock.failure is not None, 60), clock.failure
        assert clock.failure is None
        _spin_until(ex, lambda: len(client.messages.get('/glider/truth/odom', [])) >= 31
                    and len(client.messages.get(GPS_TOPIC, [])) >= 4
                    and max(client.times or [0]) == 3 * NS, 5)
    finally:
        if client is not None:
            client.close()
        for n in (plant, bridge):
            ex.remove_node(n)
            n.destroy_node()
    odom = client.messages['/glider/truth/odom']
    stamps = [t for t, _ in odom]
    # the clock waited for the bridge: every tick from 0 to 3 s, stamped in sim time
    assert stamps == [k * NS // 10 for k in range(31)]
    for t, payload in odom:
        m = TS.deserialize_cdr(payload, 'nav_msgs/msg/Odometry')
        assert m.header.stamp.sec * NS + m.header.stamp.nanosec == t
        assert m.pose.pose.position.x == pytest.approx(t / NS)
    assert max(client.times) == 3 * NS
    tf = TS.deserialize_cdr(client.messages[TF][-1][1], 'tf2_msgs/msg/TFMessage')
    assert tf.transforms[0].child_frame_id == 'glider/base_link'
    assert tf.transforms[0].transform.translation.x == pytest.approx(3.0)
    state = json.loads(client.messages[GLIDER_STATE][-1][1])
    assert state['depth_m'] == pytest.approx(2.0) and state['heading_deg'] == pytest.approx(90.0)
    # the GPS topic without a fix reaches Foxglove with NaN coordinates, which its Map panel
    # skips (it draws only finite latitude/longitude), instead of a point at (0, 0)
    gps = client.messages[GPS_TOPIC]
    assert [t for t, _ in gps] == [k * NS for k in range(4)]
    for _, payload in gps:
        fix = TS.deserialize_cdr(payload, 'sensor_msgs/msg/NavSatFix')
        assert fix.status.status == -1 and fix.position_covariance_type == 0
        assert not (math.isfinite(fix.latitude) or math.isfinite(fix.longitude))


def test_live_view_derives_transforms_fixes_and_the_true_cross_track():
    datum = Datum(59.9, 10.7)
    view = LiveView(LiveViewParams(datum=datum))
    assert view.feed('/glider/guidance/path', bytes(TS.serialize_cdr(
        path_msg(0, [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)]), 'nav_msgs/msg/Path'))) == []
    view.feed('/glider/guidance/cross_track', bytes(TS.serialize_cdr(
        point_stamped(0, 0.0, 0.0, 2), 'geometry_msgs/msg/PointStamped')))
    # on leg 2 (east along north = 100), 4 m north of it = 4 m to the left; heading 90 deg
    ned = [104.0, 30.0, 12.5]
    raw = bytes(TS.serialize_cdr(odometry(5 * NS, ned, math.pi / 2), 'nav_msgs/msg/Odometry'))
    out = {topic: (payload, t) for topic, payload, t in view.feed('/glider/truth/odom', raw)}
    assert set(out) == {TF, GLIDER_STATE, GLIDER_TRUTH_FIX}
    state = out[GLIDER_STATE][0]
    assert state['cross_track_m'] == pytest.approx(4.0) and state['leg'] == 2
    assert state['depth_m'] == pytest.approx(12.5) and state['heading_deg'] == pytest.approx(90.0)
    fix = TS.deserialize_cdr(out[GLIDER_TRUTH_FIX][0], 'sensor_msgs/msg/NavSatFix')
    back = geodetic_to_ned(fix.latitude, fix.longitude, fix.altitude, datum)
    assert np.allclose(back, ned, atol=1e-6)
    # fixes once per second only; the nav error at a shared stamp
    raw2 = bytes(TS.serialize_cdr(odometry(5 * NS + NS // 10, ned, 0.0), 'nav_msgs/msg/Odometry'))
    assert GLIDER_TRUTH_FIX not in {t for t, _, _ in view.feed('/glider/truth/odom', raw2)}
    nav = bytes(TS.serialize_cdr(odometry(5 * NS, [107.0, 34.0, 12.0], 0.0), 'nav_msgs/msg/Odometry'))
    err = {t: p for t, p, _ in view.feed('/glider/nav/odom', nav)}
    assert err['/foxglove/glider/nav_error']['nav_error_m'] == pytest.approx(5.0)


def test_layout_file_is_current_and_names_existing_topics():
    text = (REPO / foxglove_layout.LAYOUT_FILE).read_text()
    assert text == foxglove_layout.layout_text(), 'run: python -m glider_msgs_py.foxglove_layout'
    doc = json.loads(text)
    assert doc['version'] == 1
    from glider_msgs_py.foxglove_view import DERIVED

    known = set(BY_NAME) | set(DERIVED)
    panels = []

    def walk(node):
        if isinstance(node, dict):
            if node.get('type') == 'panel':
                panels.append(node)
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(doc)
    kinds = {p['panelType'] for p in panels}
    assert {'Map', 'ThreeDee', 'Plot', 'DiagnosticsSummary'} <= kinds, kinds
    paths = [s['value'] for p in panels if p['panelType'] == 'Plot' for s in p['config']['paths']]
    for path in paths:
        topic = path.split('.')[0]
        assert topic in known, path
    titles = {p.get('title') for p in panels if p['panelType'] == 'Plot'}
    assert {'depth', 'pitch', 'heading', 'cross-track error'} <= titles
