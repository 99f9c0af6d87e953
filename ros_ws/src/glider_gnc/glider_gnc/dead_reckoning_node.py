"""Dead-reckoning node: the glider's navigation from IMU/AHRS, pressure, actuators and GPS.

Steps at the IMU rate (``imu_rate_hz``, 10 Hz) with same-tick inputs ``glider_imu``,
``glider_pressure``, ``glider_actuator_state`` and ``glider_gps``; runs the batch core
``glider_gnc.navigation.DeadReckoning`` with N = 1 and publishes ``glider_nav_odom`` (ENU,
position covariance growing while submerged) at ``rate_hz`` and the depth-averaged current
estimate ``glider_nav_current`` at ``current_rate_hz``. Each surfacing fix publishes the DR
error known at that moment (fix minus DR) on ``/diagnostics``.

Sensor faults: an IMU gap (``glider_msgs_py.sensor_validity``) or a non-finite sample is
coasted through on the last good sample; a pressure sample that jumps further than a glider
can move (``navigation.depth_gate``, parameters ``depth_gate.*``) is rejected and the depth
carried on. While either lasts the node is degraded: ``degraded`` on /diagnostics names it,
and the start and end of each are published at once (WARN / OK).

``method``: rnn (LSTM observers, ``model_path`` '' = the model shipped in glider_gnc/models),
slocum (Algorithm 1), oracle (the true relative velocity through the same integration; reads
the truth topics, evaluation only) or truth (publishes the simulator's truth, with the true
current, for experiments that need perfect navigation). ``current_model``: auto (default: the
trend once the dive samples reject a steady current), constant (the thesis's: the last dive's
current held) or trend (current + rate of change).
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus

from glider_msgs_py import convert, topics
from glider_msgs_py.geodesy import Datum
from glider_msgs_py.lockstep import LockstepNode
from glider_msgs_py.runtime import run_node
from glider_msgs_py.seawater import depth_from_pressure
from glider_msgs_py.sensor_validity import imu_valid, navsatfix_corrupt
from glider_msgs_py.stamps import NS_PER_S, stamp_ns

from .navigation import (DeadReckoning, DeadReckoningParams,
                         DepthRateParams, SlocumParams, body_velocity_from_ned,
                         default_model_path, load_model)
from .navigation.dead_reckoning import METHODS, default_params
from .navigation.depth_gate import DepthGate, DepthGateParams

NODE_METHODS = METHODS + ('truth',)
_SENSORS = ['glider_imu', 'glider_pressure', 'glider_actuator_state', 'glider_gps']
_TRUTH = ['glider_truth_odom', 'glider_truth_current']


class DeadReckoningNode(LockstepNode):
    """Lockstep node 'dead_reckoning' (see glider_msgs_py.node_set)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(topics.DEAD_RECKONING, **kwargs)
        self.method = str(self._param('method', 'rnn'))
        if self.method not in NODE_METHODS:
            raise ValueError(f'parameter method: {self.method!r} is not one of {NODE_METHODS}')
        self.datum = Datum(self._param('datum_lat_deg', 59.9), self._param('datum_lon_deg', 10.7))
        initial = np.array([self._param('initial_north_m', 0.0), self._param('initial_east_m', 0.0)])
        prior = np.array([self._param('current_prior_north_mps', 0.0),
                          self._param('current_prior_east_mps', 0.0)])
        self.seed = int(self._param('seed', 1))  # the estimator draws no random numbers
        for name, value in (('initial_north_m/initial_east_m', initial),
                            ('current_prior_north_mps/current_prior_east_mps', prior)):
            if not np.all(np.isfinite(value)):
                raise ValueError(f'parameters {name}: must be finite, got {value.tolist()}')
        imu_rate = self.rate_parameter('imu_rate_hz', topics.TOPICS['glider_imu'].rate_hz)
        self.model_path = str(self._param('model_path', ''))
        self.model = None
        if self.method == 'rnn':
            path = self.model_path or str(default_model_path())
            try:
                self.model = load_model(path)
            except (FileNotFoundError, ValueError) as exc:
                raise ValueError(f'parameter model_path: {exc} (train one with scripts/train_dr.py)') from None
            self.model_path = path
        d = default_params(self.method if self.method != 'truth' else 'oracle', self.model,
                           1.0 / imu_rate)
        fix_std_m = self._param('fix_std_m', d.fix_std_m)
        self.params = DeadReckoningParams(
            method=d.method, step_period_s=d.step_period_s,
            observer_period_s=self._param('observer_period_s', d.observer_period_s),
            surface_depth_m=self._param('surface_depth_m', d.surface_depth_m),
            dive_gap_s=self._param('dive_gap_s', d.dive_gap_s),
            initial_std_m=self._param('initial_std_m', d.initial_std_m),
            fix_std_m=fix_std_m,
            velocity_error_std_mps=self._param('velocity_error_std_mps', d.velocity_error_std_mps),
            depth_rate=DepthRateParams(depth_std=self._param('depth_std_m', d.depth_rate.depth_std),
                                       accel_std=d.depth_rate.accel_std),
            slocum=SlocumParams(
                min_pitch_deg=self._param('slocum_min_pitch_deg', d.slocum.min_pitch_deg),
                angle_of_attack_deg=self._param('slocum_angle_of_attack_deg',
                                                d.slocum.angle_of_attack_deg)),
            current=replace(
                d.current,
                prior_std_mps=self._param('current_prior_std_mps', d.current.prior_std_mps),
                random_walk_mps_per_sqrt_h=self._param('current_random_walk_mps_per_sqrt_h',
                                                       d.current.random_walk_mps_per_sqrt_h),
                fix_std_m=fix_std_m,
                model=self._param('current_model', d.current.model),
                trend_prior_mps_per_h=self._param('current_trend_prior_mps_per_h',
                                                  d.current.trend_prior_mps_per_h),
                trend_random_walk_mps_per_h_per_sqrt_h=self._param(
                    'current_trend_random_walk_mps_per_h_per_sqrt_h',
                    d.current.trend_random_walk_mps_per_h_per_sqrt_h)))
        self.core = DeadReckoning(1, self.params, self.model, initial[None, :], prior[None, :])
        self.depth_gate = DepthGate(1, DepthGateParams(
            max_rate_mps=self._param('depth_gate.max_rate_mps', DepthGateParams.max_rate_mps),
            margin_m=self._param('depth_gate.margin_m', DepthGateParams.margin_m),
            relock_samples=self._param('depth_gate.relock_samples', DepthGateParams.relock_samples)))
        self._pressure_stamp = -1
        self._gated_depth = np.zeros(1)
        self.degraded: set[str] = set()
        self.last_error_m = math.nan
        self.surfacings = 0
        self._last_good: dict[str, Any] = {}

        inputs = list(_SENSORS)
        if self.method in ('oracle', 'truth'):
            inputs += _TRUTH
        for key in inputs:
            self.add_input(key)
        self.add_output('glider_nav_odom')
        self.add_output('glider_nav_current')
        self.add_step(imu_rate, self.step, inputs=inputs,
                      outputs=['glider_nav_odom', 'glider_nav_current'])

    def _param(self, name: str, default: Any) -> Any:
        if self.has_parameter(name):
            return self.get_parameter(name).value
        return self.declare_parameter(name, default).value

    # --- message -> numbers (bad values are replaced by the last good ones) ------------------
    def _checked(self, key: str, values: np.ndarray, fallback: np.ndarray) -> np.ndarray:
        if np.all(np.isfinite(values)):
            self._last_good[key] = values
            return values
        self.warn_input(key, f'non-finite values {np.asarray(values).tolist()}: last good kept')
        return self._last_good.get(key, fallback)

    def _sensors(self, t_ns: int, inputs: dict[str, Any]) -> tuple[np.ndarray, ...]:
        fallback = np.array([0.0] * 6 + [0.0, 0.0, -9.81])
        if imu_valid(inputs['glider_imu']):
            self._flag('imu', False, 'IMU samples again')
            try:
                euler, omega, force = convert.imu_to_ned(inputs['glider_imu'])
                values = np.concatenate([euler, omega, force])
            except ValueError:   # an orientation that is no rotation (zero quaternion)
                values = np.full(9, np.nan)
            imu = self._checked('glider_imu', values, fallback)
        else:
            self.counters['gap.glider_imu'] += 1
            self._flag('imu', True, 'IMU gap: coasting on the last good attitude, rates, force')
            imu = self._last_good.get('glider_imu', fallback)
        depth = self._depth(t_ns, inputs['glider_pressure'])
        try:
            act = convert.joint_state_values(inputs['glider_actuator_state'], 'glider_actuators')
        except ValueError as exc:
            self.warn_input('glider_actuator_state', str(exc))
            act = np.full(3, np.nan)
        act = self._checked('glider_actuator_state', act, np.zeros(3))
        return imu[:3], imu[3:6], imu[6:], depth, act

    def _depth(self, t_ns: int, msg) -> np.ndarray:
        """Depth of the pressure sample, gated once per new sample (held in between)."""
        stamp = stamp_ns(msg)
        if stamp == self._pressure_stamp:
            return self._gated_depth
        self._pressure_stamp = stamp
        raw = np.array([depth_from_pressure(msg.fluid_pressure)])
        depth = self._checked('glider_pressure', raw, self._gated_depth)
        if np.all(np.isfinite(raw)):
            gated, rejected = self.depth_gate.update(stamp / NS_PER_S, depth)
            if rejected[0]:
                self.warn_input('glider_pressure', f'depth {raw[0]:.2f} m is a jump from '
                                f'{self.depth_gate.z[0]:.2f} m: rejected, depth carried on')
            self._flag('pressure', bool(rejected[0]), 'depth samples rejected: depth carried on'
                       if rejected[0] else 'depth samples plausible again')
            depth = gated if np.all(np.isfinite(gated)) else depth
        self._gated_depth = depth
        return depth

    def _flag(self, name: str, active: bool, message: str) -> None:
        """Start or end a degraded condition; each change is published at once."""
        if active == (name in self.degraded):
            return
        (self.degraded.add if active else self.degraded.discard)(name)
        level = DiagnosticStatus.WARN if self.degraded else DiagnosticStatus.OK
        self.get_logger().warning(f'{self.sim_time_ns / NS_PER_S:.1f} s: {message}')
        self.publish_diagnostics(level, message, {**self.diagnostic_values(), 'event': 'degraded',
                                                  'condition': name, 'active': str(active)})

    def _new_fix(self, t_ns: int, msg) -> np.ndarray | None:
        if msg is None or stamp_ns(msg) != t_ns:
            return None  # the held fix of an earlier tick
        if navsatfix_corrupt(msg):   # NO_FIX carries NaN coordinates by convention: not counted
            self.warn_input('glider_gps', 'fix with non-finite coordinates rejected')
            return None
        pos = convert.navsatfix_to_ned(msg, self.datum)
        if pos is None:
            return None
        if not np.all(np.isfinite(pos)) or np.hypot(pos[0], pos[1]) > 1e6:
            self.warn_input('glider_gps', f'fix {pos.tolist()} m from the datum rejected')
            return None
        return pos[:2]

    # --- the step ---------------------------------------------------------------------------
    def step(self, t_ns: int, inputs: dict[str, Any]) -> dict[str, Any]:
        euler, omega, force, depth, act = self._sensors(t_ns, inputs)
        gps = self._new_fix(t_ns, inputs['glider_gps'])
        if self.method == 'truth':
            return self._truth_outputs(t_ns, inputs, omega)
        true_rel = None
        if self.method == 'oracle':
            true_rel = self._true_relative_velocity(inputs)
        self.core.step(t_ns / NS_PER_S, euler[None], omega[None], force[None], depth, act[None],
                       None if gps is None else gps[None], true_rel)
        if self.core.events.mask[0]:
            self._report_surfacing(t_ns)
        out: dict[str, Any] = {}
        if self.due('glider_nav_odom', t_ns):
            c = self.core
            std = float(c.position_std[0])
            cov = np.diag([std ** 2, std ** 2, self.params.depth_rate.depth_std ** 2])
            pos = np.array([c.position_ne[0, 0], c.position_ne[0, 1], c.depth[0]])
            out['glider_nav_odom'] = convert.odometry_msg(
                pos, euler, c.velocity_ground_body()[0], omega, position_cov_ned=cov)
        if self.due('glider_nav_current', t_ns):
            out['glider_nav_current'] = convert.vector3_msg_ned(
                [self.core.current_ne[0, 0], self.core.current_ne[0, 1], 0.0])
        return out

    def _true_relative_velocity(self, inputs: dict[str, Any]) -> np.ndarray:
        _, euler, v_frd, _ = convert.odometry_to_ned(inputs['glider_truth_odom'])
        current = convert.vector3_to_ned(inputs['glider_truth_current'])
        return (v_frd - body_velocity_from_ned(current[None], *euler[:, None])[0])[None]

    def _truth_outputs(self, t_ns: int, inputs: dict[str, Any], omega: np.ndarray) -> dict[str, Any]:
        pos, euler, v_frd, w_frd = convert.odometry_to_ned(inputs['glider_truth_odom'])
        out: dict[str, Any] = {}
        if self.due('glider_nav_odom', t_ns):
            out['glider_nav_odom'] = convert.odometry_msg(pos, euler, v_frd, w_frd,
                                                          position_cov_ned=np.eye(3) * 1e-6)
        if self.due('glider_nav_current', t_ns):
            out['glider_nav_current'] = convert.vector3_msg_ned(
                convert.vector3_to_ned(inputs['glider_truth_current']))
        return out

    # --- diagnostics ------------------------------------------------------------------------
    def _report_surfacing(self, t_ns: int) -> None:
        ev = self.core.events
        err = ev.error_ne[0]
        self.last_error_m = float(np.hypot(err[0], err[1]))
        self.surfacings += 1
        message = (f'surfacing fix: DR error {self.last_error_m:.1f} m after '
                   f'{ev.interval_s[0]:.0f} s without a fix')
        self.get_logger().info(f'{t_ns / NS_PER_S:.1f} s: {message}')
        self.publish_diagnostics(DiagnosticStatus.OK, message, {
            **self.diagnostic_values(), 'event': 'surfacing',
            'dr_error_m': f'{self.last_error_m:.3f}', 'dr_error_north_m': f'{err[0]:.3f}',
            'dr_error_east_m': f'{err[1]:.3f}', 'submerged_s': f'{ev.interval_s[0]:.1f}',
            'current_updated': str(bool(ev.current_updated[0])), 't_s': f'{t_ns / NS_PER_S:.3f}'})

    def diagnostic_values(self) -> dict[str, str]:
        c = self.core
        return {'method': self.method, 'model': self.model_path if self.model else '',
                'current_north_mps': f'{c.current_ne[0, 0]:.4f}',
                'current_east_mps': f'{c.current_ne[0, 1]:.4f}',
                'position_std_m': f'{c.position_std[0]:.2f}',
                'time_since_fix_s': f'{c.time_since_fix[0]:.1f}',
                'surfacings': str(self.surfacings), 'last_dr_error_m': f'{self.last_error_m:.3f}',
                'degraded': ','.join(sorted(self.degraded)) or 'no'}


def main(args: list[str] | None = None) -> int:
    """Run the node alone (console script ``dead_reckoning``)."""
    return run_node(lambda: DeadReckoningNode(), args)


if __name__ == '__main__':
    raise SystemExit(main())
