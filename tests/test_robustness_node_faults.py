"""Behaviour 4, node faults and shutdown (scripts/experiments/fault_matrix/case_node_faults, its
quick set): a node killed mid-run stops the run naming it with a closed, complete bag; Ctrl-C
of a per-node run and SIGTERM of a one-process run end cleanly (exit 130 / 143, complete bag);
SIGKILL of the whole run leaves a bag that reads back without gaps up to the last flush.
(The recorder killed mid-run: tests/test_analysis_killed_recorder.py.)"""
import json
import signal
import sys
from pathlib import Path

import pytest

import conftest
import evaluate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'scripts' / 'experiments' / 'fault_matrix'))
import case_node_faults as case  # noqa: E402

pytestmark = pytest.mark.slow


def test_killed_node_stops_the_run_naming_it(tmp_path):
    domain = next(conftest._domains)
    row = case.kill_node(tmp_path, domain, 'dead_reckoning', usv=False)
    fig = row.figures
    assert fig['exit_code'] == 1
    assert 'node dead_reckoning' in '\n'.join(fig['stderr_tail'])
    assert fig['closed_cleanly'] and fig['complete'], fig
    assert fig['end_s'] >= case.ACT_AT_S - 1.0                    # nothing before the kill lost
    assert fig['child_env']['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'   # behaviour 6 too
    assert fig['child_env']['ROS_DOMAIN_ID'] == str(domain) and not fig['child_env']['ROS_STATIC_PEERS']
    assert fig['node_log_errors'] == []          # the others stop between callbacks
    assert row.passed


def test_ctrl_c_of_a_per_node_run_closes_the_bag(tmp_path):
    row = case.signal_run(tmp_path, next(conftest._domains), 'Ctrl-C (per-node)', signal.SIGINT,
                          per_node=True, group=True)
    fig = row.figures
    assert fig['exit_code'] == 130
    assert fig['closed_cleanly'] and fig['complete'] and not fig['gaps'], fig
    assert fig['end_s'] >= fig['sim_at_signal_s'] - 1.0
    assert fig['node_log_errors'] == []          # no node fails in a callback while stopping
    assert row.passed


def test_sigterm_of_a_one_process_run_closes_the_bag(tmp_path):
    row = case.signal_run(tmp_path, next(conftest._domains), 'SIGTERM (one process)', signal.SIGTERM,
                          per_node=False)
    fig = row.figures
    assert fig['exit_code'] == 143 and fig['closed_cleanly'] and fig['complete'], fig
    assert (tmp_path / 'node_faults' / 'SIGTERM_one_process' / 'bag' / 'metadata.yaml').is_file()
    assert row.passed


def test_sigkill_of_the_whole_run_leaves_a_readable_bag(tmp_path):
    row = case.signal_run(tmp_path, next(conftest._domains), 'SIGKILL whole run (one process)',
                          signal.SIGKILL, per_node=False, group=True)
    fig = row.figures
    assert not fig['closed_cleanly'] and fig['messages'] > 0 and not fig['gaps']
    assert any('not closed cleanly' in p for p in fig['problems'])
    assert fig['end_s'] > 0.0
    assert fig['wall_lost_s'] <= 2.0 * case.FLUSH_PERIOD_S + 1.0   # the last flush, in wall time
    assert row.passed
    bag = tmp_path / 'node_faults' / 'SIGKILL_whole_run_one_process' / 'bag'
    out = tmp_path / 'eval.json'
    assert evaluate.main([str(bag), '--json', str(out), '--quiet']) == 0   # the user's evaluation reads it
    metrics = json.loads(out.read_text())
    assert metrics['closed_cleanly'] is False
    assert metrics['duration_s'] == pytest.approx(fig['end_s'], abs=0.2)
