"""Behaviour 2, bad input at run time: a NaN, inf or out-of-range value on every subscribed
lockstep topic, injected into the running mission graph.

One 150 s mission (glider with its optional DVL + USV, one process, recorded) with the fault injector replacing, two
to four seconds at a time, the messages of one topic after another (``FAULTS``). Each receiver
of the topic must reject or clip the value and count it (a ``warn_input`` of its own in the
window; the late original it refuses as a duplicate stamp does not count) and report the count
on /diagnostics; no node may crash; the vehicles stay within their limits.
"""
from __future__ import annotations

import math
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from fm_inprocess import GraphRun, mission, run_graph
from fm_table import Row

GROUP = '2 bad input at run time'
ZERO_Q = ('pose.pose.orientation.x=0 pose.pose.orientation.y=0 pose.pose.orientation.z=0 '
          'pose.pose.orientation.w=0')
IMU_ZERO_Q = 'orientation.x=0 orientation.y=0 orientation.z=0 orientation.w=0'
# a submerged glider's NO_FIX message has NaN coordinates: claim a fix at the datum first, so
# that the one bad field is what the receivers have to catch
GPS_FIX = 'status.status=0 latitude=59.9 longitude=10.7 altitude=0 '
# (start s, length s, topic key, assignments, receivers that must reject/clip and count it)
FAULTS = [
    (40, 2, 'glider_actuator_command', 'position[0]=nan', ['glider_plant']),
    (44, 2, 'glider_actuator_command', 'position[2]=5.0', ['glider_plant']),
    (48, 2, 'glider_truth_odom', 'pose.pose.position.z=nan',
     ['imu_sensor', 'pressure_sensor', 'gps_sensor', 'dvl_sensor', 'acoustic_positioning']),
    # acoustic_positioning reads only the glider's position from it: a bad attitude is no input
    (52, 2, 'glider_truth_odom', ZERO_Q, ['imu_sensor', 'pressure_sensor', 'gps_sensor',
                                          'dvl_sensor']),
    (56, 2, 'glider_truth_accel', 'accel.linear.x=inf', ['imu_sensor']),
    (60, 2, 'glider_actuator_state', 'position[0]=nan', ['dead_reckoning', 'autopilot']),
    (64, 2, 'glider_imu', 'angular_velocity.z=nan', ['dead_reckoning', 'autopilot']),
    (68, 2, 'glider_imu', IMU_ZERO_Q, ['dead_reckoning', 'autopilot']),
    (72, 2, 'glider_pressure', 'fluid_pressure=nan', ['dead_reckoning', 'autopilot']),
    (76, 2, 'glider_pressure', 'fluid_pressure=1e9', ['dead_reckoning', 'autopilot']),
    (80, 2, 'glider_gps', GPS_FIX + 'latitude=nan', ['dead_reckoning', 'guidance']),
    (84, 2, 'glider_gps', GPS_FIX + 'latitude=95.0', ['dead_reckoning', 'guidance']),
    (88, 2, 'glider_nav_odom', 'pose.pose.position.x=nan', ['guidance']),
    (92, 2, 'glider_reference', 'position[0]=nan', ['autopilot']),
    (96, 2, 'glider_reference', 'position[1]=3.0', ['autopilot']),
    (100, 2, 'usv_thruster_command', 'velocity[0]=nan', ['usv_plant']),
    (104, 2, 'usv_thruster_command', 'velocity[1]=1e6', ['usv_plant']),
    (108, 2, 'usv_truth_odom', 'pose.pose.position.x=nan', ['usv_navigation', 'acoustic_positioning']),
    (112, 2, 'usv_truth_odom', ZERO_Q, ['usv_navigation', 'acoustic_positioning']),
    (116, 2, 'usv_nav_odom', ZERO_Q, ['acoustic_positioning', 'cb_tracker', 'usv_autopilot']),
    (120, 2, 'usv_nav_odom', 'twist.twist.linear.x=inf', ['cb_tracker', 'usv_autopilot']),
    (124, 4, 'usv_acoustic_fix', 'pose.covariance[0]=1.0 pose.pose.position.x=nan',
     ['target_estimator']),
    (128, 4, 'usv_acoustic_fix', 'pose.covariance[0]=1.0 pose.covariance[7]=-4.0',
     ['target_estimator']),
    (132, 2, 'usv_target', ZERO_Q, ['cb_tracker']),
    (136, 2, 'usv_reference', 'position[0]=nan', ['usv_autopilot']),
    (140, 2, 'usv_reference', 'position[0]=1000.0', ['usv_autopilot']),
    (144, 2, 'glider_autopilot_status', 'position[0]=nan', ['guidance']),
    (146, 2, 'glider_truth_current', 'vector.x=nan', ['dvl_sensor']),
]
DURATION_S = 150.0
SETTLE_S = 1.5     # a receiver's step may read the last injected stamp up to this much later
DEPTH_LIMIT_M = 65.0   # the mission's 60 m band plus the overshoot of an inflection


def spec_text(fault: tuple) -> str:
    """The injector's spec string of a FAULTS entry."""
    start, length, key, sets, _ = fault
    return f'{key} {start} {start + length} {sets}'


def fault_name(fault: tuple) -> str:
    """A short unique name: topic key and the assignment that makes the fault."""
    sets = fault[3]
    if 'orientation.w=0' in sets:
        return f'{fault[2]} zero quaternion'
    for enabling in (GPS_FIX, 'pose.covariance[0]=1.0 '):   # make it a fix first
        sets = sets.replace(enabling, '')
    return f'{fault[2]} {sets}'


def run_faulted(tmp: Path, domain_id: int, record: bool = False) -> GraphRun:
    """The 150 s mission with every fault of FAULTS."""
    cfg = mission({'duration_s': DURATION_S, 'seed': 3, 'glider': {'dvl': True}})
    return run_graph(cfg, tmp, domain_id, faults=[spec_text(f) for f in FAULTS], record=record)


def reported_rejections(run: GraphRun, node: str) -> int:
    """Sum of the ``count.rejected.*`` values of the node's last /diagnostics status."""
    status = run.last_status(node)
    if status is None:
        return 0
    return sum(int(kv.value) for kv in status.values if kv.key.startswith('count.rejected.'))


def fault_figures(run: GraphRun, fault: tuple) -> dict[str, Any]:
    """Per receiver: own rejections in the window, the first reason, what /diagnostics says."""
    start, length, key, _, receivers = fault
    out: dict[str, Any] = {'injected': run.injector.injected[key]}
    for node in receivers:
        own = run.warned(node, start, start + length + SETTLE_S)
        out[node] = {'reads_topic': key in run.nodes[node]._inputs, 'own_rejections': len(own),
                     'reason': own[0][3][:120] if own else None,
                     'reported_rejections': reported_rejections(run, node)}
    return out


def limits_figures(run: GraphRun) -> dict[str, Any]:
    """The vehicles' final state against their limits."""
    plant = run.nodes['glider_plant'].plant
    state = np.concatenate([plant.eta[0], plant.nu[0], plant.actuators[0]])
    lo, hi = np.asarray(plant.params.actuators.lower), np.asarray(plant.params.actuators.upper)
    act = plant.actuators[0]
    usv = run.nodes['usv_plant'].x[0]
    return {'glider_finite': bool(np.all(np.isfinite(state))),
            'actuators_in_limits': bool(np.all(act >= lo - 1e-9) and np.all(act <= hi + 1e-9)),
            'depth_m': round(float(plant.eta[0][2]), 2),
            'usv_finite': bool(np.all(np.isfinite(usv))),
            'usv_range_m': round(math.hypot(usv[0] - plant.eta[0][0], usv[1] - plant.eta[0][1]), 1),
            'sim_s': run.clock.sim_time_s, 'wall_s': round(run.wall_s, 1)}


def rows(run: GraphRun) -> list[Row]:
    """One row per fault, and one for the run as a whole."""
    out = []
    for fault in FAULTS:
        fig = fault_figures(run, fault)
        ok = fig['injected'] > 0 and all(
            fig[n]['reads_topic'] and fig[n]['own_rejections'] > 0
            and fig[n]['reported_rejections'] >= fig[n]['own_rejections'] for n in fault[4])
        observed = '; '.join(f'{n}: {fig[n]["own_rejections"]}x "{fig[n]["reason"]}"' for n in fault[4])
        out.append(Row(GROUP, f'inject {fault_name(fault)}',
                       f'{", ".join(fault[4])} reject or clip {fault[3]} on {fault[2]} '
                       f'({fault[0]}-{fault[0] + fault[1]} s), count it on /diagnostics',
                       f'{fig["injected"]} messages injected; {observed}', '-', ok, fig))
    lim = limits_figures(run)
    ok = (run.clock.finished and lim['glider_finite'] and lim['actuators_in_limits']
          and 0.0 <= lim['depth_m'] <= DEPTH_LIMIT_M and lim['usv_finite'])
    out.append(Row(GROUP, 'inject: the whole run',
                   f'no node crashes, the run ends at {DURATION_S:.0f} s, glider and USV within '
                   'their limits',
                   f'ended at {lim["sim_s"]:.1f} s, glider depth {lim["depth_m"]} m, actuators in '
                   f'limits: {lim["actuators_in_limits"]}, USV {lim["usv_range_m"]} m from the glider',
                   '-', bool(ok), lim))
    return out


def run(out: Path, domain_id: int, quick: bool = False) -> list[Row]:
    """The case group (quick and full are the same 150 s run)."""
    work = out / 'runtime_input'
    work.mkdir(parents=True, exist_ok=True)
    try:
        graph = run_faulted(work, domain_id, record=True)
    except Exception as exc:   # a node crashed: that is the observation
        return [Row(GROUP, 'inject: the whole run', 'no node crashes',
                    f'{type(exc).__name__}: {exc}', 'the rest of the run', False,
                    {'traceback': traceback.format_exc()[-2000:]})]
    return rows(graph)
