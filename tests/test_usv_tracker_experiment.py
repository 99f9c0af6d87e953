"""The usv_tracking experiment in its --quick form: outputs and the behaviour they show."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / 'scripts' / 'experiments' / 'usv_tracking' / 'run.py'


@pytest.mark.slow
def test_quick_experiment_writes_results_and_plots(tmp_path):
    proc = subprocess.run([sys.executable, str(SCRIPT), '--out', str(tmp_path), '--quick',
                           '--standoff-radii', '250'],
                          capture_output=True, text=True, timeout=600, env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr[-2000:]
    res = json.loads((tmp_path / 'results.json').read_text())
    for name in res['plots']:
        assert (tmp_path / name).stat().st_size > 10_000, name
    assert set(res['plots']) >= {'tracks.png', 'range.png', 'energy.png', 'estimator_error.png',
                                 'control.png', 'standoff_tradeoff.png'}
    runs = res['runs']
    assert len(runs) == 8 and res['settings']['duration_s'] == 600.0
    # the trade-off rows: the default 150 m and the extra 250 m stand-off, per case
    trade = {(r['case'], r['radius_m']): r for r in res['standoff_tradeoff']}
    assert set(trade) == {(c, r) for c in ('case1_spiral', 'case2_sawtooth') for r in (150.0, 250.0)}
    wide, default = trade[('case2_sawtooth', 250.0)], trade[('case2_sawtooth', 150.0)]
    assert wide['max_slant_range_after_convergence_m'] > default['max_slant_range_after_convergence_m']
    assert wide['energy_saving_vs_intercept_los'] == pytest.approx(
        1.0 - runs['case2_sawtooth/standoff_250m']['propeller_energy_kj']
        / runs['case2_sawtooth/intercept_los']['propeller_energy_kj'])
    for case in ('case1_spiral', 'case2_sawtooth'):
        for mode in ('intercept_los', 'intercept_direct'):
            r = runs[f'{case}/{mode}']
            assert r['range_convergence_s'] is not None and r['range_p95_m'] <= 20.0
            assert r['estimator_error_rms_m'] < 5.0
        so = runs[f'{case}/standoff']
        assert so['max_slant_range_after_convergence_m'] <= res['settings']['acoustic']['max_range_m']
        assert so['propeller_energy_kj'] < runs[f'{case}/intercept_los']['propeller_energy_kj']
    # the spiralling glider drifts with the same current as the USV: stand-off holds station
    assert runs['case1_spiral/standoff']['propeller_energy_kj'] < 1.0
    assert len(res['targets']) == 6 and all(isinstance(t['met'], bool) for t in res['targets'])


def test_bad_duration_is_refused(tmp_path):
    proc = subprocess.run([sys.executable, str(SCRIPT), '--out', str(tmp_path), '--duration', '-5'],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and '--duration' in proc.stderr


def test_bad_standoff_radius_is_refused(tmp_path):
    proc = subprocess.run([sys.executable, str(SCRIPT), '--out', str(tmp_path), '--quick',
                           '--standoff-radii', '200,-5'], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and '--standoff-radii' in proc.stderr and 'radius_m' in proc.stderr
