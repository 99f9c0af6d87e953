"""Metrics of a synthetic bag against values worked out by hand from the run's definition.

The bag is written with rosbags (tests/analysis_synthetic.py); every expected figure below is
derived from ``SyntheticRun``'s formulas (weave amplitude, drift rate, dive times, ...), not
from the analysis code.
"""
import math

import numpy as np
import pytest

from analysis_synthetic import SyntheticRun
from glider_msgs_py.analysis import evaluate, load_run
from glider_msgs_py.analysis.actuators import PumpEnergyParams
from glider_msgs_py.analysis.metrics import EvaluationParams
from glider_msgs_py.analysis.report import compare_table, flatten, markdown_summary

RUN = SyntheticRun()


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    return RUN.write(tmp_path_factory.mktemp('syn') / 'bag', summary='{"sim_s": 330.0, "wall_s": 11.0, "rtf": 30.0, "exit_code": 0}')


@pytest.fixture(scope='module')
def metrics(bag):
    return evaluate(load_run(bag)).metrics


def _samples(t0, t1, hz=10):
    return np.arange(int(round(t0 * hz)), int(round(t1 * hz)) + 1) / hz


def test_cross_track_of_the_true_position_per_leg_and_overall(metrics):
    a, offset = RUN.weave, RUN.offset2
    # leg 1: y = -A sin(2 pi t / P) over whole periods: mean |y| = 2A/pi, RMS = A/sqrt(2)
    leg1, leg2 = metrics['cross_track_legs']
    assert (leg1['leg'], leg2['leg']) == (1, 2)
    assert leg1['mean_abs_m'] == pytest.approx(2 * a / math.pi, rel=2e-3)
    assert leg1['rms_m'] == pytest.approx(a / math.sqrt(2), rel=2e-3)
    assert leg1['max_abs_m'] == pytest.approx(a, rel=1e-6)
    # leg 2 from t = 200 s: the first sample sits on the waypoint (0), all others 3 m left
    n2 = len(_samples(RUN.t_switch, RUN.duration))
    assert leg2['mean_abs_m'] == pytest.approx(offset * (n2 - 1) / n2, rel=1e-9)
    assert leg2['from_ne'] == [RUN.leg1, 0.0] and leg2['to_ne'] == [RUN.leg1, RUN.leg2]
    n1 = len(_samples(0, RUN.t_switch)) - 1
    y1 = a * np.abs(np.sin(2 * math.pi * np.arange(n1) / 10 / RUN.weave_period))
    y = np.concatenate([y1, [0.0], np.full(n2 - 1, offset)])
    assert metrics['cross_track_mean_abs_m'] == pytest.approx(np.mean(y), rel=1e-6)
    assert metrics['cross_track_rms_m'] == pytest.approx(np.sqrt(np.mean(y * y)), rel=1e-6)


def test_waypoints_surfacings_and_run_figures(metrics):
    assert metrics['waypoints_reached'] == 1 and metrics['waypoints_total'] == 2
    assert metrics['mission_done'] is False and metrics['mission_aborted'] is False
    assert metrics['surfacings'] == len(RUN.dives)
    # the true position when the guidance declared waypoint 1 reached (t = 200 s) is on it
    assert metrics['waypoint_true_distance_at_reach_m'] == [pytest.approx(0.0, abs=1e-6)]
    assert metrics['duration_s'] == pytest.approx(RUN.duration)
    assert metrics['rtf'] == 30.0 and metrics['closed_cleanly'] is True and metrics['problems'] == []
    assert metrics['navigation_method'] == 'slocum'


def _arc_length(t0, t1):
    t = np.linspace(t0, t1, 20001)
    ne = np.array([RUN.truth_ne(x) for x in t])
    return float(np.sum(np.linalg.norm(np.diff(ne, axis=0), axis=1)))


def test_dr_error_at_each_surfacing_in_metres_and_percent_of_distance(metrics):
    rows = metrics['dr_surfacings']
    assert len(rows) == 2
    for row, (a, b), tf in zip(rows, RUN.dives, RUN.fix_times()):
        # the last navigation sample before the fix is 0.5 s earlier (2 Hz); east drift since a
        expected = RUN.drift * (tf - 0.5 - a)
        assert row['fix_s'] == pytest.approx(tf)
        assert row['dr_error_m'] == pytest.approx(expected, abs=1e-9)
        # submerged: from the first 10 Hz sample deeper than 1 m to the first one back above
        grid = _samples(a - 1, b + 1)
        depth = np.array([RUN.depth(x) for x in grid])
        t_down = grid[np.argmax(depth > 1.0)]
        t_up = grid[np.argmax((grid > t_down) & (depth <= 1.0))]
        assert row['dive_start_s'] == pytest.approx(t_down) and row['surfaced_s'] == pytest.approx(t_up)
        dist = _arc_length(t_down, t_up)
        assert row['distance_submerged_m'] == pytest.approx(dist, rel=2e-3)
        assert row['dr_error_pct_distance'] == pytest.approx(100 * expected / dist, rel=2e-3)
        # the DR node's own (GPS-measured) report is carried along
        assert row['dr_error_reported_m'] == pytest.approx(RUN.drift * (tf - a), abs=1e-3)
    dr = metrics['dr_error_at_surfacing_m']
    assert dr['values'] == [pytest.approx(r['dr_error_m']) for r in rows]
    assert dr['max'] == pytest.approx(RUN.drift * (RUN.fix_times()[1] - 0.5 - RUN.dives[1][0]))
    assert metrics['nav_error_m']['max'] == pytest.approx(dr['max'], abs=1e-9)


def test_usv_range_and_acoustic_shares(metrics):
    t = _samples(0, RUN.duration)
    d = np.array([RUN.truth_ne(x) for x in t]) - np.array(RUN.usv_ne)
    r = np.hypot(d[:, 0], d[:, 1])
    rng = metrics['usv_range_m']
    assert rng['p50'] == pytest.approx(np.median(r), rel=1e-9)
    assert rng['p95'] == pytest.approx(np.percentile(r, 95), rel=1e-9)
    assert rng['max'] == pytest.approx(r.max(), rel=1e-9)
    assert metrics['acoustic_in_range_share'] == 1.0
    assert metrics['acoustic_fix_share'] == pytest.approx(83 / 166)  # every other 0.5 Hz ping


def test_actuator_travel_and_pump_energy(metrics):
    travel = metrics['actuator_travel']
    # per dive m_b: 0 -> +0.3 -> -0.3 -> 0 (1.2 kg); shifter 0.38 -> 0.42 -> 0.38 (0.08 m)
    assert travel['buoyancy_pump_kg'] == pytest.approx(1.2 * len(RUN.dives))
    assert travel['mass_shifter_m'] == pytest.approx(0.08 * len(RUN.dives))
    assert travel['mass_roller_rad'] == 0.0
    # pumping out 0.6 kg at the bottom: rho g z * (0.6 / rho) = 0.6 g z, z between the two
    # samples around the switch (19.967 m and 20 m); the 0.3 kg at the surface costs nothing
    z = 0.5 * (RUN.depth_max + RUN.depth(RUN.dives[0][0] + 0.5 * (RUN.dives[0][1] - RUN.dives[0][0]) - 0.1))
    work = len(RUN.dives) * 0.6 * 9.81 * z
    assert metrics['pump_hydraulic_work_J'] == pytest.approx(work, rel=1e-3)
    assert metrics['pump_energy_J'] == pytest.approx(work / 0.5, rel=1e-3)
    assert metrics['pump_pumped_out_l'] == pytest.approx(len(RUN.dives) * 0.6 / 1025 * 1e3, rel=1e-9)


def test_efficiency_and_acoustic_range_options_change_the_figures(bag):
    ev = evaluate(load_run(bag), EvaluationParams(pump=PumpEnergyParams(efficiency=0.25),
                                                  acoustic_range_m=60.0))
    m = ev.metrics
    assert m['pump_energy_J'] == pytest.approx(4 * m['pump_hydraulic_work_J'])
    t = _samples(0, RUN.duration)
    d = np.array([RUN.truth_ne(x) for x in t]) - np.array(RUN.usv_ne)
    slant = np.sqrt(np.sum(d ** 2, axis=1) + np.array([RUN.depth(x) for x in t]) ** 2)
    assert m['acoustic_in_range_share'] == pytest.approx(np.mean(slant <= 60.0), abs=1e-12)


def test_reports_hold_the_numbers(metrics):
    md = markdown_summary(metrics)
    assert f'{metrics["cross_track_mean_abs_m"]:.4g}' in md and '| 2 | 100, 0 | 100, 60 |' in md
    flat = flatten(metrics)
    assert flat['usv_range_m.p95'] == metrics['usv_range_m']['p95']
    table = compare_table([('a', metrics), ('b', {**metrics, 'cross_track_mean_abs_m': 9.5})])
    row = next(line for line in table.splitlines() if line.startswith('| cross_track_mean_abs_m |'))
    assert row.split('|')[2].strip() == f'{metrics["cross_track_mean_abs_m"]:.4g}'
    assert row.split('|')[3].strip() == '9.5'


def test_an_aborted_mission_stops_following_like_a_finished_one():
    from glider_msgs_py.analysis.mission_events import ENDED, Transition, state_at
    trs = [Transition(10.0, 'DIVING', 'SURFACING', 'waypoint 1 reached', 2),
           Transition(20.0, 'SURFACING', 'ABORTED', 'autopilot aborted to the surface', 2)]
    t = np.array([0.0, 15.0, 19.9, 20.0, 30.0])
    states = state_at(t, trs)
    assert list(states) == ['DIVING', 'SURFACING', 'SURFACING', 'ABORTED', 'ABORTED']
    assert list(~np.isin(states, ENDED)) == [True, True, True, False, False]


def test_gps_series_ignores_no_fix_messages_and_claimed_fixes_without_coordinates():
    from glider_msgs_py import convert
    from glider_msgs_py.analysis.series import gps_fixes
    from glider_msgs_py.geodesy import Datum
    from glider_msgs_py.stamps import set_stamp

    datum = Datum(59.9, 10.7)
    msgs = [convert.navsatfix_msg(None, datum), convert.navsatfix_msg([30.0, -20.0, 0.0], datum, 2.5, 5.0),
            convert.navsatfix_msg([30.0, -20.0, 0.0], datum, 2.5, 5.0)]
    msgs[2].latitude = math.nan                    # claims a fix without a latitude
    for k, m in enumerate(msgs):
        set_stamp(m, k * 10 ** 9)
    assert math.isnan(msgs[0].latitude)            # no fix: NaN position, not (0, 0)
    g = gps_fixes([(k * 10 ** 9, m) for k, m in enumerate(msgs)], datum)
    assert g.valid.tolist() == [False, True, False]
    assert np.allclose(g.ned[1], [30.0, -20.0, 0.0], atol=1e-6)
    assert np.isnan(g.ned[[0, 2]]).all()
