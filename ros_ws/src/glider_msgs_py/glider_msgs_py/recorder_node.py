"""Recorder: every topic of the run, raw (CDR), into a rosbag2 directory with MCAP storage.

Subscribes with raw subscriptions to every topic the lockstep nodes announce plus the event
topics, and writes them with ``rosbags`` (profile ros2, ros2msg schemas, cdr messages, offered
QoS in the metadata). Log times are sim time: the header stamp for lockstep topics, the latest
tick for event topics. From the vehicles' true odometry it adds a ``/tf`` stream
(tf2_msgs/TFMessage, built with ``cdr_codec``) so Foxglove's 3D panel shows the vehicles; the
USV's transform is logged 1 ns after the glider's of the same tick (stamps unchanged), so the
two come out of the bag in the same order whatever order they arrived in.
Messages go into the open MCAP chunk in one call each (``mcap_fast_write``); in the one-process
graph the lockstep topics and /clock arrive through the in-process transport. It takes part in
the lockstep: ``/recorder/progress`` at t says every message stamped <= t is written, which
keeps the run from outpacing the disk (no message is lost). Chunks are flushed to disk every
``flush_period_s`` of wall time, so a killed run keeps all but the last moments;
``destroy_node`` (Ctrl-C, SIGTERM, end of run) closes the bag cleanly.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from . import qos as qos_profiles
from .cdr_codec import codec_for
from .intra_process import TopicReader
from .light_msgs import light_class
from .lockstep import ANNOUNCE_READER_QOS, LockstepNode
from .mcap_fast_write import close_chunk, fast_writer
from .runtime import run_node
from .topics import BY_NAME, TOPICS, message_class

EVENT_TOPICS = ('clock', 'diagnostics', 'glider_path', 'glider_set_path', 'announce')
TF_SOURCES = ('glider_truth_odom', 'usv_truth_odom')
TF_TOPIC = '/tf'
_ODOM = codec_for('nav_msgs/msg/Odometry')
_TF = codec_for('tf2_msgs/msg/TFMessage')
_TransformStamped = light_class('geometry_msgs/msg/TransformStamped')
_Transform = light_class('geometry_msgs/msg/Transform')
_Header = light_class('std_msgs/msg/Header')


def bag_qos(profile: QoSProfile) -> Qos:
    """rosbags' QoS record of an rclpy QoS profile (written to the bag's metadata)."""
    history = {HistoryPolicy.KEEP_LAST: QosHistory.KEEP_LAST,
               HistoryPolicy.KEEP_ALL: QosHistory.KEEP_ALL}.get(profile.history, QosHistory.SYSTEM_DEFAULT)
    reliability = {ReliabilityPolicy.RELIABLE: QosReliability.RELIABLE,
                   ReliabilityPolicy.BEST_EFFORT: QosReliability.BEST_EFFORT}.get(
        profile.reliability, QosReliability.SYSTEM_DEFAULT)
    durability = {DurabilityPolicy.VOLATILE: QosDurability.VOLATILE,
                  DurabilityPolicy.TRANSIENT_LOCAL: QosDurability.TRANSIENT_LOCAL}.get(
        profile.durability, QosDurability.SYSTEM_DEFAULT)
    zero = QosTime(0, 0)
    return Qos(history, profile.depth, reliability, durability, zero, zero,
               QosLiveliness.AUTOMATIC, zero, False)


class RecorderNode(LockstepNode):
    """Node 'recorder': writes the run to ``bag_path`` (a new rosbag2 directory)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(kwargs.pop('node_name', 'recorder'), **kwargs)
        path = self.declare_parameter('bag_path', '').value
        if not path:
            raise ValueError("recorder: parameter 'bag_path' (the bag directory to create) is empty")
        self.bag_path = Path(path)
        if self.bag_path.exists():
            raise FileExistsError(f'recorder: bag directory {self.bag_path} exists already')
        self.record_tf = bool(self.declare_parameter('record_tf', True).value)
        flush_s = float(self.declare_parameter('flush_period_s', 2.0).value)
        self.reads_everything = True
        self.follow_clock = True      # /clock is recorded, and event log times follow it
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.writer = Writer(self.bag_path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self._fast_write = fast_writer(self.writer)
        self.message_counts: dict[str, int] = {}
        self._connections: dict[str, Any] = {}
        self._closed = False
        self.add_output('recorder_progress')
        self._progress_inputs = self.add_step(
            self.rate_parameter('progress_rate_hz', TOPICS['recorder_progress'].rate_hz),
            self._progress, inputs=[], outputs=['recorder_progress'])
        self._event_readers = []
        for key in EVENT_TOPICS:
            spec = TOPICS[key]
            qos = ANNOUNCE_READER_QOS if key == 'announce' else qos_profiles.profile(spec.qos)
            self._connection(spec.name)
            if key == 'clock':
                continue   # read by the lockstep base (on_clock_message)
            self._event_readers.append(TopicReader(
                self, message_class(spec.msg_type), spec.name, qos,
                lambda data, n=spec.name: self._write_event(n, data)))
        if self.record_tf:
            self._tf_conn = self.writer.add_connection(
                TF_TOPIC, 'tf2_msgs/msg/TFMessage', typestore=self.typestore,
                offered_qos_profiles=[bag_qos(qos_profiles.profile('lockstep'))])
        self.create_timer(flush_s, self.flush, clock=Clock(clock_type=ClockType.STEADY_TIME))

    # --- bag --------------------------------------------------------------------------------
    def _connection(self, topic: str) -> Any:
        conn = self._connections.get(topic)
        if conn is None:
            spec = BY_NAME[topic]
            profile = ANNOUNCE_READER_QOS if spec.key == 'announce' else qos_profiles.profile(spec.qos)
            conn = self.writer.add_connection(topic, spec.msg_type, typestore=self.typestore,
                                              offered_qos_profiles=[bag_qos(profile)])
            self._connections[topic] = conn
            self.message_counts[topic] = 0
        return conn

    def _write(self, topic: str, t_ns: int, data: bytes) -> None:
        if self._closed:
            return
        self._fast_write(self._connection(topic), t_ns, data)
        self.message_counts[topic] += 1

    def _write_event(self, topic: str, data: bytes) -> None:
        self._write(topic, self.sim_time_ns, bytes(data))

    def flush(self) -> None:
        """Write the pending chunk to disk (so a killed run keeps what was recorded)."""
        storage = getattr(self.writer, 'storage', None)
        if self._closed or storage is None:
            return
        chunk = getattr(storage, 'chunk', None)
        if chunk is not None and chunk.msgs and hasattr(storage, 'close_chunk'):
            close_chunk(storage)
        if hasattr(storage, 'bio'):
            storage.bio.flush()

    def close(self) -> None:
        """Close the bag (metadata.yaml and the MCAP summary are written)."""
        if not self._closed:
            self._closed = True
            self.writer.close()

    def destroy_node(self) -> None:
        """Close the bag, then destroy the node."""
        self.close()
        for reader in self._event_readers:
            reader.destroy()
        super().destroy_node()

    # --- lockstep ---------------------------------------------------------------------------
    def on_announce(self, info: dict[str, Any]) -> None:
        if info['node'] == self.get_name():
            return
        for topic in info['outputs']:
            spec = BY_NAME.get(topic)
            if spec is None or not spec.lockstep or spec.key in self._inputs:
                continue
            self.add_input(spec.key, raw=True)
            self._progress_inputs.append(spec.key)
            self._connection(topic)

    def on_clock_message(self, t_ns: int, data: bytes) -> None:
        self._write(TOPICS['clock'].name, t_ns, bytes(data))

    def on_input_message(self, key: str, t_ns: int, msg: Any) -> None:
        data = bytes(msg)
        if self._closed:
            return
        topic = TOPICS[key].name
        self._fast_write(self._connection(topic), t_ns, data)
        self.message_counts[topic] += 1
        if self.record_tf and key in TF_SOURCES:
            self._write_tf(t_ns + TF_SOURCES.index(key), data)

    def _write_tf(self, t_ns: int, data: bytes) -> None:
        odom = _ODOM.decode(data)
        pose = odom.pose.pose
        header = odom.header
        header.frame_id = header.frame_id or 'map'
        # the transform of the body frame in map is the odometry pose (Point and Vector3 share
        # their fields, the encoder reads attributes)
        tf = _TF.cls(transforms=[_TransformStamped(
            header=header, child_frame_id=odom.child_frame_id,
            transform=_Transform(translation=pose.position, rotation=pose.orientation))])
        self._fast_write(self._tf_conn, t_ns, _TF.encode(tf))
        self.message_counts[TF_TOPIC] = self.message_counts.get(TF_TOPIC, 0) + 1

    def _progress(self, t_ns: int, inputs: dict[str, Any]) -> dict[str, Any]:
        return {'recorder_progress': _Header()}

    def diagnostic_values(self) -> dict[str, str]:
        return {'bag': str(self.bag_path), 'messages': str(sum(self.message_counts.values()))}


def main(args: list[str] | None = None) -> None:
    """Run the recorder alone (``--ros-args -p bag_path:=DIR``)."""
    sys.exit(run_node(RecorderNode, args))


if __name__ == '__main__':
    main()
