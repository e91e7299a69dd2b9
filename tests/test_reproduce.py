"""`bearing-twin reproduce`: each of the paper's quantitative statements as an assertion with a tolerance.

One quick run of the whole command (about 10 s here) feeds the item tests through its results.json, so
what is tested is what the command writes. Where the model disagrees with the paper (friction torque,
3-4x ratio) the tests pin the model's own behaviour and the physics that explains it.
"""
import json
import math
import subprocess
import sys

import pytest

from bearing_twin.cli.main import main
from bearing_twin.reproduce import inner_race_ratio, table1
from bearing_twin.reproduce.runs import Context, Durations

pytestmark = [pytest.mark.slow,         # the paper reproduction runs
              pytest.mark.timeout(300)]   # the report took 26 s here under load

PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


@pytest.fixture(scope='module')
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp('reproduce') / 'out'
    assert main(['reproduce', '--out', str(out), '--quick']) == 0
    data = json.loads((out / 'results.json').read_text())
    return out, data['items']


def test_writes_report_with_every_item_and_its_figures(report):
    out, items = report
    text = (out / 'REPORT.md').read_text()
    assert set(items) == {'table1', 'spall_shapes', 'startup', 'envelope_spectra', 'efficiency',
                          'friction_cases', 'inner_race_ratio'}
    for item in items.values():
        assert f'## {item["title"]}' in text
        assert item['agrees'] in ('yes', 'partly', 'no')
        for fig in item['figures']:
            assert (out / fig).read_bytes()[:8] == PNG_MAGIC
            assert f']({fig})' in text
    assert sum(len(i['figures']) for i in items.values()) == 6


def test_table1_and_eq49_depth(report):
    v = report[1]['table1']['values']
    d, s = 6.76e-3, 1e-3
    assert v['h_spall_mm'] == pytest.approx((d / 2 - math.sqrt(d * d / 4 - s * s / 4)) * 1e3, rel=1e-12)
    assert v['h_spall_mm'] == pytest.approx(0.03715, rel=table1.DEPTH_TOLERANCE)
    for row in v['rows']:
        if 'Eq. 49' not in row['quantity']:
            assert row['model'] == pytest.approx(row['paper'], rel=1e-12), row['quantity']


def test_rectangular_outer_race_spall_gives_the_largest_response(report):
    v = report[1]['spall_shapes']['values']
    # the paper's ordering, by at least 3 % (the model gives 10-20 %)
    assert v['accel_ratio_rect_parab'] > 1.03
    assert v['accel_ratio_rect_tri'] > 1.03
    assert v['parabolic']['accel_peak_median_m_s2'] > v['triangular']['accel_peak_median_m_s2']
    # ...but not in the displacement: the 37 um spall unloads the ball for any profile (within 1 %)
    assert v['disp_spread_fraction'] < 0.01
    assert 0.5 < v['rectangular']['disp_deviation_peak_um'] < 3.0
    assert v['healthy_accel_peak_m_s2'] < 1e-2 * v['parabolic']['accel_peak_median_m_s2']


def test_startup_lag_follows_the_friction_torque(report):
    v = report[1]['startup']['values']
    # the model's additional friction is far below the paper's 0.036 N m (docs/model.md): < 10 % of the
    # healthy Eq. (45) friction, which is itself 70x below the paper's figure
    assert abs(v['additional_friction_n_m']) < 0.1 * v['friction_healthy_n_m']
    assert v['friction_healthy_n_m'] < 0.036 / 50
    assert abs(v['spall']['steady_lag_rpm']) < 0.01
    # with the paper's 0.036 N m the faulty start-up lags the healthy one, by what the balance predicts
    p = v['paper_friction']
    assert v['paper_friction_added_n_m'] == pytest.approx(0.036, rel=0.05)
    assert p['fraction_behind'] > 0.95
    assert p['steady_lag_rpm'] > 0.5
    assert p['steady_lag_rpm'] == pytest.approx(p['predicted_lag_rpm'], rel=0.05)
    assert p['t95_s'] > v['t95_healthy_s']


@pytest.mark.parametrize('case', ['fig18', 'fig19', 'fig20'])
def test_envelope_lines_at_the_fault_frequencies(report, case):
    r = report[1]['envelope_spectra']['values']['cases'][case]
    for h in r['harmonics']:
        assert abs(h['rel_error']) < 0.015, h          # within 1.5 % (PEAK_TOLERANCE)
        assert h['height_db'] > 15, h
    if r['location'] == 'inner_race':
        assert min(r['sidebands_db']) > 10             # +- shaft frequency: load-zone modulation
    else:                                              # Fig. 18: the dominant peak aligns with BPFO
        assert r['strongest_near_fundamental_hz'] == pytest.approx(r['fault_hz'], rel=0.015)
    assert r['diagnose_verdict'] == r['location']


def test_efficiency_falls_with_friction_as_the_power_balance_predicts(report):
    v = report[1]['efficiency']['values']
    rated = v['rated']
    assert rated['healthy']['speed_rpm'] == pytest.approx(1415, abs=5)
    assert rated['healthy']['efficiency'] == pytest.approx(0.71, abs=0.005)
    assert rated['contaminated']['efficiency'] == pytest.approx(0.675, abs=0.002)
    assert v['drop_points'] == pytest.approx(v['predicted_drop_points'], rel=0.05)
    curves = sorted(v['curves'].values(), key=lambda c: c['friction_coefficient'])
    for c in curves:
        for p in c['points']:
            assert p['efficiency'] == pytest.approx(p['predicted_efficiency'], abs=1e-3)
            assert abs(p['balance_residual']) < 1e-3          # measured: 2e-5
            assert p['efficiency_from_losses'] == pytest.approx(p['efficiency'], abs=2e-4)
    # more friction, lower efficiency, at every load
    for a, b in zip(curves, curves[1:]):
        for pa, pb in zip(a['points'], b['points']):
            assert pb['efficiency'] < pa['efficiency'] - 1e-3


def test_friction_box_plots_scale_with_mu_not_with_spalls(report):
    cases = report[1]['friction_cases']['values']['cases']
    mu = report[1]['efficiency']['values']['contaminated_mu']
    healthy = cases['healthy']['median_n_m']
    assert cases['contaminated (raised mu)']['median_n_m'] / healthy == pytest.approx(mu / 0.001, rel=0.02)
    for name, c in cases.items():
        assert c['q1_n_m'] <= c['median_n_m'] <= c['q3_n_m']
        if 'race' in name or 'ball' in name:
            assert c['median_n_m'] == pytest.approx(healthy, rel=0.05), name
    assert (cases['outer race, parabolic']['q3_n_m'] - cases['outer race, parabolic']['q1_n_m']
            > 2 * (cases['healthy']['q3_n_m'] - cases['healthy']['q1_n_m']))


def test_rectangular_to_parabolic_inner_race_ratio_is_reported_as_it_is(report):
    v = report[1]['inner_race_ratio']['values']
    # rectangular above parabolic, but nowhere near the paper's 3-4x (see REPORT.md)
    assert 1.0 < v['ratio_same_length'] < 2.0
    assert v['ratio_paper_pair'] < 2.0


def test_same_seed_same_numbers_other_seed_other_numbers(tmp_path):
    tiny = Durations(ratio_s=0.25, settle_s=0.05)

    def values(seed):
        return inner_race_ratio.run(Context(out_dir=tmp_path, durations=tiny, seed=seed)).values

    a, b, c = values(3), values(3), values(4)
    assert a == b
    assert a['rectangular 1.1 mm'] != c['rectangular 1.1 mm']


def test_bad_out_is_one_error_line(tmp_path, capsys):
    f = tmp_path / 'file'
    f.write_text('x')
    assert main(['reproduce', '--out', str(f)]) == 2
    assert main(['reproduce', '--out', str(tmp_path / 'no' / 'such')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith('bearing-twin reproduce: error: --out') for line in err)
    proc = subprocess.run([sys.executable, '-m', 'bearing_twin', 'reproduce', '--out', str(f)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and 'Traceback' not in proc.stderr
