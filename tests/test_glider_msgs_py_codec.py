"""CDR codec and light messages: byte-compatible with rclpy for every registry type.

For random contents (strings and sequences of every length class, every primitive type):
- the codec's bytes equal ``rclpy.serialization.serialize_message`` outside the CDR padding
  (rclpy leaves padding and its size-estimate slack uninitialised; the codec zeroes padding);
- rclpy deserialises the codec's bytes to the original message, the codec decodes rclpy's bytes
  (eagerly and lazily) to the same values, and rosbags re-serialises them byte for byte;
- rosidl objects and light objects of the same contents encode identically.
"""
import pickle
import random

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore

from glider_msgs_py.cdr_codec import codec_for, decode, encode, to_light, type_name_of
from glider_msgs_py.light_msgs import LightMessage, light_class
from glider_msgs_py.msg_schema import PRIM_SIZE, rosidl_class, schema
from glider_msgs_py.topics import TOPICS

REGISTRY_TYPES = sorted({t.msg_type for t in TOPICS.values()})
EXTRA_TYPES = ['rosgraph_msgs/msg/Clock', 'std_msgs/msg/Header', 'diagnostic_msgs/msg/KeyValue',
               'geometry_msgs/msg/TransformStamped', 'sensor_msgs/msg/CameraInfo',
               'sensor_msgs/msg/PointCloud2', 'sensor_msgs/msg/BatteryState',
               'std_msgs/msg/Float32MultiArray', 'std_msgs/msg/Int8MultiArray',
               'std_msgs/msg/Int16MultiArray', 'std_msgs/msg/UInt64MultiArray',
               'std_msgs/msg/ByteMultiArray', 'std_msgs/msg/Empty', 'std_msgs/msg/Bool']
ALL_TYPES = REGISTRY_TYPES + EXTRA_TYPES
LENGTHS = [0, 1, 2, 3, 4, 5, 7, 8, 9, 16, 17]
CHARS = 'abcXYZ019_/ ' + 'éø水'   # multi-byte UTF-8 too: the CDR length counts bytes
INT_RANGES = {'b': (-2 ** 7, 2 ** 7 - 1), 'B': (0, 2 ** 8 - 1), 'h': (-2 ** 15, 2 ** 15 - 1),
              'H': (0, 2 ** 16 - 1), 'i': (-2 ** 31, 2 ** 31 - 1), 'I': (0, 2 ** 32 - 1),
              'q': (-2 ** 63, 2 ** 63 - 1), 'Q': (0, 2 ** 64 - 1)}
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


# --- random contents as a plain tree ----------------------------------------------------------
def random_prim(ch, rng):
    if ch == '?':
        return rng.random() < 0.5
    if ch == 'c':
        return bytes([rng.randrange(256)])
    if ch == 'f':
        return float(np.float32(rng.uniform(-1e6, 1e6)))
    if ch == 'd':
        return rng.choice([0.0, -1.5, rng.uniform(-1e9, 1e9), rng.uniform(-1e-9, 1e-9)])
    lo, hi = INT_RANGES[ch]
    return rng.choice([lo, hi, 0, rng.randint(lo, hi)])


def random_one(ft, rng):
    if ft.kind == 'prim':
        return random_prim(ft.prim, rng)
    if ft.kind == 'string':
        return ''.join(rng.choice(CHARS) for _ in range(rng.choice(LENGTHS)))
    return random_tree(ft.struct, rng)


def random_tree(type_name, rng):
    tree = {}
    for name, ft in schema(type_name).fields:
        if ft.container == 'array':
            tree[name] = [random_one(ft.element, rng) for _ in range(ft.size)]
        elif ft.container == 'sequence':
            n = rng.choice([k for k in LENGTHS if not ft.size or k <= ft.size])
            tree[name] = [random_one(ft.element, rng) for _ in range(n)]
        else:
            tree[name] = random_one(ft, rng)
    return tree


def build(type_name, tree, factory):
    """A message object of ``factory(type_name)`` (rosidl or light class) with these contents."""
    obj = factory(type_name)()
    for name, ft in schema(type_name).fields:
        v = tree[name]
        if ft.kind == 'struct':
            v = [build(ft.struct, e, factory) for e in v] if ft.container else build(ft.struct, v, factory)
        setattr(obj, name, v)
    return obj


def plain(msg, type_name):
    """Nested Python values of any message object (rosidl arrays, numpy, light lists)."""
    out = {}
    for name, ft in schema(type_name).fields:
        v = getattr(msg, name)
        conv = (lambda e: plain(e, ft.struct)) if ft.kind == 'struct' else (lambda e: norm(ft.prim, e))
        out[name] = [conv(e) for e in v] if ft.container else conv(v)
    return out


def norm(ch, v):
    if isinstance(v, str):
        return v
    if ch == 'c':
        return bytes(v) if isinstance(v, (bytes, bytearray)) else bytes([int(v)])
    if ch in 'fd':
        return float(v)
    if ch == '?':
        return bool(v)
    return int(v)


# --- reference layout (positions of the CDR padding) ---------------------------------------------
def padding_positions(type_name, tree):
    """(body size, set of padding offsets) of a message, offsets from the end of the header."""
    state = {'pos': 0}
    pads = set()

    def prim(ch):
        size = PRIM_SIZE[ch]
        while state['pos'] % size:
            pads.add(state['pos'])
            state['pos'] += 1
        state['pos'] += size

    def one(ft, v):
        if ft.kind == 'prim':
            prim(ft.prim)
        elif ft.kind == 'string':
            prim('I')
            state['pos'] += len(v.encode()) + 1
        else:
            walk(ft.struct, v)

    def walk(t, v):
        fields = schema(t).fields
        if not fields:
            prim('B')
        for name, ft in fields:
            if ft.container == 'sequence':
                prim('I')
            for e in (v[name] if ft.container else [v[name]]):
                one(ft.element, e)

    walk(type_name, tree)
    return state['pos'], pads


@pytest.mark.parametrize('type_name', ALL_TYPES)
def test_codec_matches_rclpy_and_rosbags_for_random_contents(type_name):
    rng = random.Random(type_name)
    ros_cls = rosidl_class(type_name)
    codec = codec_for(type_name)
    for _ in range(25):
        tree = random_tree(type_name, rng)
        ros = build(type_name, tree, rosidl_class)
        light = build(type_name, tree, light_class)
        expected = plain(ros, type_name)
        mine = codec.encode(light)
        assert codec.encode(ros) == mine                      # rosidl objects encode the same
        theirs = serialize_message(ros)
        size, pads = padding_positions(type_name, tree)
        assert len(mine) == 4 + size and len(theirs) >= len(mine)
        assert mine[:4] == theirs[:4] == b'\x00\x01\x00\x00'
        for i in range(size):
            if i in pads:
                assert mine[4 + i] == 0, (type_name, i)
            else:
                assert mine[4 + i] == theirs[4 + i], (type_name, i)
        assert plain(deserialize_message(mine, ros_cls), type_name) == expected
        assert plain(codec.decode(theirs), type_name) == expected
        assert plain(codec.lazy(theirs), type_name) == expected
        rb = TYPESTORE.deserialize_cdr(mine, type_name)
        assert bytes(TYPESTORE.serialize_cdr(rb, type_name)) == mine


@pytest.mark.parametrize('type_name', ALL_TYPES)
def test_light_classes_mirror_the_rosidl_classes(type_name):
    ros_cls, cls = rosidl_class(type_name), light_class(type_name)
    assert cls._fields == tuple(s.lstrip('_') for s in ros_cls.__slots__ if s != '_check_fields')
    assert cls.get_fields_and_field_types() == ros_cls.get_fields_and_field_types()
    assert plain(cls(), type_name) == plain(ros_cls(), type_name)           # same defaults
    assert codec_for(type_name).encode(cls()) == encode(ros_cls())
    assert type_name_of(cls()) == type_name_of(ros_cls()) == type_name


def test_constants_keywords_equality_and_pickle():
    status = light_class('sensor_msgs/msg/NavSatStatus')
    from sensor_msgs.msg import NavSatStatus
    assert status.STATUS_FIX == NavSatStatus.STATUS_FIX and status.SERVICE_GPS == 1
    assert status().status == NavSatStatus().status == -2                   # .msg default
    odom_cls = light_class('nav_msgs/msg/Odometry')
    with pytest.raises(TypeError):
        odom_cls(1)
    with pytest.raises(TypeError):
        odom_cls(nonsense=1)
    a, b = odom_cls(child_frame_id='x'), odom_cls(child_frame_id='x')
    assert a == b and a is not b and a.pose is not b.pose
    b.pose.covariance[3] = 1.0
    assert a != b and a.pose.covariance[3] == 0.0                           # fresh lists
    assert pickle.loads(pickle.dumps(b)) == b
    assert repr(a).startswith("nav_msgs.msg.Odometry(header=std_msgs.msg.Header(stamp=")


def test_lazy_message_decodes_on_first_use_and_keeps_a_write():
    codec = codec_for('nav_msgs/msg/Odometry')
    m = codec.cls(child_frame_id='glider/base_link')
    m.header.frame_id = 'map'
    m.pose.pose.position.x = 12.5
    data = codec.encode(m)
    lazy = codec.lazy(data)
    assert isinstance(lazy, codec.cls) and type(lazy) is not codec.cls     # not decoded yet
    lazy.child_frame_id = 'other'                                          # a write decodes first
    assert type(lazy) is codec.cls
    assert lazy.child_frame_id == 'other' and lazy.header.frame_id == 'map'
    assert lazy.pose.pose.position.x == 12.5
    assert codec.lazy(data) == m and to_light(deserialize_message(data, rosidl_class(codec.type_name))) == m


def test_bad_fields_are_named():
    odom = light_class('nav_msgs/msg/Odometry')()
    odom.pose.covariance = [0.0] * 35
    with pytest.raises(ValueError, match=r'Odometry\.pose\.covariance: 35 values, expected 36'):
        encode(odom)
    odom = light_class('nav_msgs/msg/Odometry')()
    odom.header.stamp.sec = 2 ** 31
    with pytest.raises(ValueError, match=r'header\.stamp\.sec: 2147483648 is out of range'):
        encode(odom)
    joints = light_class('sensor_msgs/msg/JointState')(name=['a', 3])
    with pytest.raises(ValueError, match=r'JointState\.name\[1\]: 3 is not a string'):
        encode(joints)
    imu = light_class('sensor_msgs/msg/Imu')()
    imu.angular_velocity.x = 'fast'
    with pytest.raises(ValueError, match=r'Imu\.angular_velocity\.x: .fast. is not a number'):
        encode(imu)


def test_truncated_or_foreign_bytes_are_rejected():
    data = encode(light_class('nav_msgs/msg/Odometry')(child_frame_id='glider/base_link'))
    with pytest.raises(ValueError, match='nav_msgs/msg/Odometry: cannot decode 40 bytes'):
        decode(data[:40], 'nav_msgs/msg/Odometry')
    with pytest.raises(ValueError, match='not little-endian CDR'):
        decode(b'\x00\x00' + data[2:], 'nav_msgs/msg/Odometry')


def test_types_without_rosidl_come_from_the_rosbags_store():
    tf = codec_for('tf2_msgs/msg/TFMessage')
    msg = tf.cls(transforms=[light_class('geometry_msgs/msg/TransformStamped')(child_frame_id='glider/base_link')])
    msg.transforms[0].transform.rotation.w = 1.0
    data = tf.encode(msg)
    back = TYPESTORE.deserialize_cdr(data, 'tf2_msgs/msg/TFMessage')
    assert back.transforms[0].child_frame_id == 'glider/base_link'
    assert back.transforms[0].transform.rotation.w == 1.0
    assert bytes(TYPESTORE.serialize_cdr(back, 'tf2_msgs/msg/TFMessage')) == data
    assert tf.decode(data) == msg and isinstance(msg, LightMessage)


def test_a_no_fix_navsatfix_keeps_its_nan_coordinates_through_every_codec():
    """NO_FIX is sent with NaN latitude/longitude/altitude (convert.navsatfix_msg): the light
    codec, rclpy and rosbags agree on the bytes and all read NaN back (not 0, 0)."""
    import math
    import struct

    from glider_msgs_py import convert
    from glider_msgs_py.geodesy import Datum

    type_name = 'sensor_msgs/msg/NavSatFix'
    light = convert.navsatfix_msg(None, Datum(59.9, 10.7))
    ros = rosidl_class(type_name)(status=rosidl_class('sensor_msgs/msg/NavSatStatus')(status=-1, service=1),
                                  latitude=math.nan, longitude=math.nan, altitude=math.nan)
    mine = codec_for(type_name).encode(light)
    assert mine == codec_for(type_name).encode(ros)
    assert struct.pack('<d', math.nan) in mine
    theirs = serialize_message(ros)
    for back in (codec_for(type_name).decode(mine), codec_for(type_name).lazy(mine),
                 codec_for(type_name).decode(theirs), deserialize_message(mine, rosidl_class(type_name)),
                 TYPESTORE.deserialize_cdr(mine, type_name)):
        assert back.status.status == -1 and back.position_covariance_type == 0
        assert all(math.isnan(v) for v in (back.latitude, back.longitude, back.altitude))
    rb = TYPESTORE.deserialize_cdr(mine, type_name)
    assert bytes(TYPESTORE.serialize_cdr(rb, type_name)) == mine
