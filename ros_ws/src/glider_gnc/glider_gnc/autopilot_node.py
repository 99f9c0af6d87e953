"""Autopilot node: pitch PID (mass shifter), heading PID (mass roller) and bang-bang VBS.

Reads, all same-tick: the guidance references (``glider_reference``: ENU yaw, glide pitch
magnitude, depth band, surface request), the AHRS attitude and gyro rates (``glider_imu``), the
depth transducer (``glider_pressure``) and the measured actuator positions
(``glider_actuator_state``). Publishes the actuator setpoints (``glider_actuator_command``:
r_x, gamma, m_b) and whether it has aborted (``glider_autopilot_status``, for the guidance) at
``rate_hz`` (default 2 Hz), and its state on ``/diagnostics`` (VBS phase, errors, saturation;
at once on every phase change, and every ``diagnostics_period_s``).

Parameters: see ``glider_gnc.control.params_io`` (``--ros-args --params-file
config/autopilot_tuned.yaml``, written by ``scripts/identify_and_tune.py``); ``gains_preset``
('thesis' | 'paper') sets the defaults of every key the file leaves out. A measurement that is
NaN/inf (or a reference out of range) is not used: the last good value is held (or the value
clipped), counted and reported.

Sensor faults: an IMU gap (``glider_msgs_py.sensor_validity``) holds the last good attitude; a
pressure sample that jumps further than a glider can move is rejected and the depth carried on
(``glider_gnc.navigation.depth_gate``, parameters ``depth_gate.*``). The abort rule: without a
usable depth for ``abort.depth_loss_s`` (10 s) or without IMU samples for ``abort.imu_loss_s``
(60 s) the autopilot aborts the mission to the surface: it flies the surfacing (buoyant, climb
trim) whatever guidance asks, for the rest of the run, and says so on /diagnostics (ERROR).
0 disables a rule.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus

from glider_msgs_py import convert, topics
from glider_msgs_py.frames import yaw_to_heading
from glider_msgs_py.lockstep import LockstepNode
from glider_msgs_py.runtime import run_node
from glider_msgs_py.seawater import depth_from_pressure
from glider_msgs_py.sensor_validity import imu_valid
from glider_msgs_py.stamps import NS_PER_S, stamp_ns

from .control import Autopilot, VbsPhase, default_autopilot_params
from .control.autopilot import PITCH_ABS_MAX
from .control.params_io import from_flat, to_flat
from .navigation.depth_gate import DepthGate, DepthGateParams

INPUTS = ['glider_reference', 'glider_imu', 'glider_pressure', 'glider_actuator_state']
_PARAM_PREFIXES = ('pitch.', 'heading.', 'vbs.')


class AutopilotNode(LockstepNode):
    """Lockstep node 'autopilot' (see glider_msgs_py.node_set)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(topics.AUTOPILOT, **kwargs)
        preset = self.declare_parameter('gains_preset', 'thesis').value
        defaults = to_flat(default_autopilot_params(preset))
        rate = self.rate_parameter('rate_hz', topics.TOPICS['glider_actuator_command'].rate_hz)
        flat: dict[str, Any] = {'rate_hz': rate}
        for key, value in defaults.items():
            if key != 'rate_hz':
                flat[key] = self.declare_parameter(key, value).value
        self._check_unknown_overrides(set(defaults))
        self.params = from_flat(flat)
        self.autopilot = Autopilot(self.params, 1)
        self._last: dict[str, np.ndarray] = {}
        self._last_phase: int | None = None
        self.depth_gate = DepthGate(1, DepthGateParams(
            max_rate_mps=self.declare_parameter('depth_gate.max_rate_mps',
                                                DepthGateParams.max_rate_mps).value,
            margin_m=self.declare_parameter('depth_gate.margin_m', DepthGateParams.margin_m).value,
            relock_samples=self.declare_parameter('depth_gate.relock_samples',
                                                  DepthGateParams.relock_samples).value))
        self.depth_loss_s = float(self.declare_parameter('abort.depth_loss_s', 10.0).value)
        self.imu_loss_s = float(self.declare_parameter('abort.imu_loss_s', 60.0).value)
        self._good_s = {'depth': 0.0, 'imu': 0.0}    # sim time of the last usable sample
        self._usable = {'depth': False, 'imu': False}  # this step's sample was usable
        self._pressure_stamp = -1
        self.aborted: str | None = None

        for key in INPUTS:
            self.add_input(key)
        self.add_output('glider_actuator_command', rate)
        self.add_output('glider_autopilot_status', rate)
        self.add_step(rate, self.step, inputs=INPUTS,
                      outputs=['glider_actuator_command', 'glider_autopilot_status'])

    def _check_unknown_overrides(self, known: set[str]) -> None:
        overrides = getattr(self, '_parameter_overrides', {}) or {}
        unknown = sorted(k for k in overrides if k.startswith(_PARAM_PREFIXES) and k not in known)
        if unknown:
            raise ValueError(f'autopilot: unknown parameters {unknown} (see '
                             'glider_gnc.control.params_io for the names)')

    # --- inputs -------------------------------------------------------------------------
    def _held(self, key: str, value: np.ndarray, reason: str) -> np.ndarray | None:
        """``value`` if finite (and remembered), else the last good one (None if none yet)."""
        if np.all(np.isfinite(value)):
            self._last[key] = value
            return value
        self.warn_input(key, f'{reason}: last good value held')
        return self._last.get(key)

    def _reference(self, msg) -> np.ndarray | None:
        try:
            yaw, pitch_abs, dmin, dmax, surface = convert.joint_state_values(msg, 'glider_reference')
        except ValueError as exc:
            self.warn_input('glider_reference', str(exc))
            return self._last.get('glider_reference')
        if math.isfinite(pitch_abs) and not 0.0 <= pitch_abs < PITCH_ABS_MAX:
            self.warn_input('glider_reference', f'pitch_abs {pitch_abs:.3f} rad outside '
                            f'[0, pi/4): clipped')
            pitch_abs = min(max(pitch_abs, 0.0), PITCH_ABS_MAX)
        if math.isfinite(dmin) and math.isfinite(dmax) and not 0.0 <= dmin < dmax:
            self.warn_input('glider_reference', f'depth band [{dmin}, {dmax}] m is not '
                            '0 <= depth_min < depth_max: last good band held')
            last = self._last.get('glider_reference')
            if last is None:
                return None
            dmin, dmax = last[2], last[3]
        ref = np.array([yaw_to_heading(yaw), pitch_abs, dmin, dmax, 1.0 if surface >= 0.5 else 0.0])
        return self._held('glider_reference', ref, 'non-finite reference')

    def _attitude(self, msg) -> np.ndarray | None:
        self._usable['imu'] = False
        if not imu_valid(msg):
            self.counters['gap.glider_imu'] += 1
            return self._last.get('glider_imu')
        try:
            euler, omega, _ = convert.imu_to_ned(msg)
        except ValueError as exc:
            self.warn_input('glider_imu', str(exc))
            return self._last.get('glider_imu')
        value = np.concatenate([euler, omega])
        self._usable['imu'] = bool(np.all(np.isfinite(value)))
        return self._held('glider_imu', value, 'non-finite attitude')

    def _depth(self, msg) -> np.ndarray | None:
        stamp = stamp_ns(msg)
        if stamp == self._pressure_stamp:
            return self._last.get('glider_pressure')   # the same sample (a faster step)
        self._pressure_stamp = stamp
        depth = np.array([depth_from_pressure(float(msg.fluid_pressure))])
        self._usable['depth'] = bool(np.all(np.isfinite(depth)))
        if self._usable['depth']:
            gated, rejected = self.depth_gate.update(stamp / NS_PER_S, depth)
            if rejected[0]:
                self._usable['depth'] = False
                self.warn_input('glider_pressure', f'depth {depth[0]:.2f} m is a jump from '
                                f'{self.depth_gate.z[0]:.2f} m: rejected, depth carried on')
                self._last['glider_pressure'] = gated
                return gated
        return self._held('glider_pressure', depth, 'non-finite pressure')

    def _actuators(self, msg) -> np.ndarray | None:
        try:
            pos = convert.joint_state_values(msg, 'glider_actuator_state')
        except ValueError as exc:
            self.warn_input('glider_actuator_state', str(exc))
            return self._last.get('glider_actuator_state')
        return self._held('glider_actuator_state', pos, 'non-finite actuator state')

    def _check_abort(self, t_s: float) -> None:
        """The abort rule (module docstring): latch a surfacing when a sensor is gone too long."""
        for sensor, usable in self._usable.items():
            if usable:
                self._good_s[sensor] = t_s
        if self.aborted is not None:
            return
        for sensor, limit in (('depth', self.depth_loss_s), ('imu', self.imu_loss_s)):
            lost = t_s - self._good_s[sensor]
            if limit > 0.0 and lost >= limit:
                self.aborted = f'no usable {sensor} for {lost:.1f} s'
                self.counters['abort'] += 1
                message = f'abort to the surface: {self.aborted}'
                self.get_logger().error(f'{t_s:.1f} s: {message}')
                self.publish_diagnostics(DiagnosticStatus.ERROR, message,
                                         {**self.diagnostic_values(), 'event': 'abort'})
                return

    # --- step ---------------------------------------------------------------------------
    def step(self, t_ns: int, inputs: dict[str, Any]) -> dict[str, Any]:
        ref = self._reference(inputs['glider_reference'])
        att = self._attitude(inputs['glider_imu'])
        depth = self._depth(inputs['glider_pressure'])
        self._check_abort(t_ns / NS_PER_S)
        if self.aborted is not None and ref is not None:
            ref = ref.copy()
            ref[4] = 1.0      # surface, whatever guidance asks
        act = self._actuators(inputs['glider_actuator_state'])
        if act is None:
            act = self._last.get('command', np.array([
                0.5 * (self.params.pitch.trim_dive + self.params.pitch.trim_climb), 0.0, 0.0]))
        if ref is None or att is None or depth is None:
            self.counters['held_no_measurement'] += 1
            command = act          # nothing good to act on yet: keep the actuators where they are
        else:
            command = self.autopilot.step(t_ns / NS_PER_S, ref[0], ref[1], ref[2], ref[3],
                                          ref[4] > 0.5, att[None, :3], att[None, 3:], depth,
                                          act[None])[0]
            self._report_phase_change()
        self._last['command'] = command
        return {'glider_actuator_command':
                convert.joint_state_msg('glider_actuator_command', position=command),
                'glider_autopilot_status': convert.joint_state_msg(
                    'glider_autopilot_status', position=[float(self.aborted is not None)])}

    def _report_phase_change(self) -> None:
        phase = int(self.autopilot.vbs.phase[0])
        if phase != self._last_phase:
            self.counters[f'phase.{VbsPhase(phase).name}'] += 1
            self._last_phase = phase
            self.publish_diagnostics(DiagnosticStatus.OK, f'phase {VbsPhase(phase).name}',
                                     self.diagnostic_values())

    def diagnostic_values(self) -> dict[str, str]:
        values = self.autopilot.diagnostics(0)
        values['aborted'] = self.aborted or 'no'
        return values


def main(args: list[str] | None = None) -> int:
    """Run the autopilot node alone (its own process)."""
    return run_node(AutopilotNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
