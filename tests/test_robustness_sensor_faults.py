"""Behaviour 3, sensor faults (scripts/experiments/fault_matrix/case_sensor_faults): an IMU gap,
pressure spikes and an acoustic dropout are coasted through and flagged, the mission goes on;
no GPS fix for a whole surfacing: the guidance dives on after its timeout; an IMU gap beyond
the abort rule's 60 s: the autopilot aborts to the surface. Plus the bounded-memory check of
behaviour 5 on the same run (every input buffer of every node stays short)."""
import sys
from pathlib import Path

import pytest

import conftest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'scripts' / 'experiments' / 'fault_matrix'))
import case_sensor_faults as case  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope='module')
def coast(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('coast')
    run = case.run_coast(tmp, next(conftest._domains))
    return run, case.coast_figures(run, tmp / 'bag')


@pytest.fixture(scope='module')
def abort(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('abort')
    run = case.run_abort(tmp, next(conftest._domains))
    return run, case.abort_figures(run, tmp / 'bag')


def test_imu_gap_is_coasted_and_flagged(coast):
    _, fig = coast
    assert fig['imu_gap_samples_sent'] == 300                     # 30 s at 10 Hz
    assert fig['dr_gap_samples'] == 300 and fig['autopilot_gap_samples'] == 60
    (t0, lvl0, msg0), (t1, lvl1, _) = fig['dr_imu_events']
    assert (lvl0, lvl1) == (1, 0) and 'coasting' in msg0            # WARN at the start, OK after
    assert t0 == pytest.approx(60.0) and t1 == pytest.approx(90.0)
    assert fig['aborted'] is None
    start_err, end_err = fig['nav_error_at_gap_start_end_m']
    assert end_err < start_err + 15.0                                # coasting, not lost


def test_pressure_spikes_are_rejected_by_every_reader(coast):
    _, fig = coast
    assert fig['spikes_sent'] >= 3
    assert fig['dr_pressure_rejected'] == fig['spikes_sent']
    assert fig['autopilot_pressure_rejected'] == fig['spikes_sent']
    assert fig['max_depth_m'] <= case.DEPTH_LIMIT_M


def test_acoustic_dropout_coasts_the_target_track(coast):
    _, fig = coast
    events = fig['target_estimator_events']
    assert fig['acoustic_dropout_injected'] == 60                   # 2 min at 0.5 Hz
    assert events[0][1] == 1 and 85.0 <= events[0][0] <= 95.0      # WARN ~30 s into it
    assert events[1][1] == 0 and 180.0 <= events[1][0] <= 190.0     # OK when fixes return
    assert fig['usv_range_m'] < 50.0


def test_no_gps_fix_for_a_whole_surfacing_dives_on(abort):
    _, fig = abort
    (t, level, message), = [e for e in fig['guidance_transitions'] if 'no GPS fix' in e[2]]
    assert level == 1 and t == pytest.approx(case.FIX_TIMEOUT_S) and 'AWAITING_FIX -> DIVING' in message
    std = dict(fig['nav_position_std_m'])
    assert max(v for t, v in std.items() if 60.0 <= t <= 170.0) > 3.0 * std[0.0]


def test_imu_gap_beyond_the_rule_aborts_to_the_surface(abort):
    run, fig = abort
    (t, level, message), = fig['aborts']
    assert level == 2 and t == pytest.approx(179.5) and 'imu' in message
    assert fig['final_depth_m'] < 1.0 and fig['max_depth_m'] <= case.DEPTH_LIMIT_M
    assert run.nodes['autopilot'].aborted is not None
    assert all(r.passed for r in case.abort_rows(fig))
    # the guidance reads the autopilot's status of 179.5 s at its next tick and ends the mission
    (t_end, level_end, message_end), = [e for e in fig['guidance_transitions'] if '-> ABORTED' in e[2]]
    assert level_end == 2 and t_end == 180.0 and 'autopilot aborted' in message_end
    assert fig['guidance_transitions'][-1][2] == message_end       # nothing after it


def test_input_buffers_stay_bounded(coast):
    """The lockstep base prunes what no step will read again: after 240 s no node holds more
    than a few messages per input (a growing buffer is a memory leak of a long run)."""
    run, _ = coast
    sizes = {(name, key): len(inp.buffer) for name, node in run.nodes.items()
             for key, inp in node._inputs.items()}
    assert max(sizes.values()) <= 3, {k: v for k, v in sizes.items() if v > 3}
