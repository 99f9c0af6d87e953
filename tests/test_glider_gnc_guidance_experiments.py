"""The chapter-4 experiments in their --quick form: outputs written, figures consistent."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]


def experiment(name):
    path = REPO / 'scripts' / 'experiments' / name / 'run.py'
    spec = importlib.util.spec_from_file_location(f'experiment_{name}', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(name, tmp_path, *extra):
    out = tmp_path / name
    assert experiment(name).main(['--out', str(out), '--quick', *extra]) == 0
    results = json.loads((out / 'results.json').read_text())
    for fig in results['figures']:                  # PNG names inside --out
        assert (out / fig).is_file() and (out / fig).stat().st_size > 10_000
    return results


@pytest.mark.slow
def test_lookahead_quick(tmp_path):
    r = run('lookahead', tmp_path)
    rows = {row['lookahead_m']: row for row in r['runs']}
    assert sorted(rows) == [7.0, 10.0, 15.0, 20.0]
    # a short look-ahead overshoots the path more than a long one (Fig. 4.3)
    assert rows[7.0]['overshoot_m'] > rows[20.0]['overshoot_m'] + 1.0
    assert rows[7.0]['crossings_during_approach'] >= rows[20.0]['crossings_during_approach']


@pytest.mark.slow
def test_los_vs_ilos_quick(tmp_path):
    r = run('los_vs_ilos', tmp_path)
    los, ilos = r['runs']['los'], r['runs']['ilos']
    # the current pushes LOS to a parallel path on the downstream (east, y_e > 0) side
    assert los['mean_cross_track_m'] > 3.0
    assert los['mean_cross_track_m'] == pytest.approx(los['predicted_offset_m'], rel=0.3)
    assert ilos['mean_abs_cross_track_m'] < 0.6 * los['mean_abs_cross_track_m']
    assert set(r['targets']) == {'ilos_mean_abs_cross_track_below_m', 'ilos_met',
                                 'los_keeps_steady_offset'}


@pytest.mark.slow
def test_dr_paths_quick(tmp_path):
    r = run('dr_paths', tmp_path, '--navigation', 'slocum')
    for name in ('straight', 'zigzag'):
        row = r['runs'][name]
        assert row['surfacings'] >= 1                   # the 300 s first dive ended
        assert len(row['dr_error_at_fixes_m']) >= 1 and row['dr_error_mean_m'] > 0.0
        assert np.isfinite(row['mean_abs_cross_track_m'])


@pytest.mark.slow
def test_current_sweep_quick(tmp_path):
    r = run('current_sweep', tmp_path, '--navigation', 'slocum')
    assert len(r['runs']) == 4
    assert {(x['law'], x['direction_deg']) for x in r['runs']} == {
        ('ilos', 90.0), ('ilos', 270.0), ('los', 90.0), ('los', 270.0)}
    for x in r['runs']:
        assert x['thesis_m'] > 20.0 and np.isfinite(x['mean_abs_cross_track_m'])
    table = (tmp_path / 'current_sweep' / 'results.md').read_text()
    assert '| ILOS | 90 |' in table and ' / 34.6' in table
    for x in r['runs']:
        # the glider is faster through the water than this 0.2 m/s current
        assert 0.25 < x['speed_through_water_mps'] < 0.6
        if x['below_target']:
            assert x['why_above_target'] is None and x['excess_over_target_m'] == 0.0
        else:
            assert x['why_above_target'] and x['excess_over_target_m'] > 0.0
            assert f"| {x['excess_over_target_m']:.1f} | {x['why_above_target']} |" in table


@pytest.mark.slow
def test_a_sweep_run_flies_the_same_through_the_node_graph(tmp_path, ros_domain):
    """--graph flies run 1 with its current's seed: the same trajectory as in the batch."""
    graph = run('current_sweep', tmp_path / 'graph', '--navigation', 'slocum', '--graph',
                '--runs', '1', '--domain-id', str(ros_domain))
    batch = run('current_sweep', tmp_path / 'batch', '--navigation', 'slocum', '--workers', '1')
    (g,) = graph['runs']
    b = next(x for x in batch['runs'] if (x['law'], x['direction_deg']) == (g['law'], g['direction_deg']))
    assert b['seed'] == 1_200_270
    # the bag's 10 Hz truth and the batch's 1 Hz log: the same largest error, the means close
    assert g['max_abs_cross_track_m'] == pytest.approx(b['max_abs_cross_track_m'], rel=1e-9)
    assert g['mean_abs_cross_track_m'] == pytest.approx(b['mean_abs_cross_track_m'], abs=0.2)
