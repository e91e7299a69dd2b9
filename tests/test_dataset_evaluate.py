"""`bearing-twin evaluate-dataset` on a small generated dataset: every large spall is found."""
import json

import pytest

from bearing_twin.cli.main import main

pytestmark = pytest.mark.slow          # builds and evaluates a dataset

# 1800 and 2400 rpm: 0.4 s segments resolve the sidebands there (the analysis needs 0.35 s at 1800 rpm).
# Outer-race spalls at 6 o'clock, in the load zone (a spall at the top of an unloaded ring is not struck).
SPEC = """\
seed: 4
duration_s: 0.4
channels: [accel_y]
axes:
  fault.location: [none, outer_race, inner_race]
  fault.length_mm: [1.0]
  fault.angle_deg: 270
  operating.speed_setpoint_rpm: [1800, 2400]
  sensor.noise_density_m_s2_per_sqrt_hz: [5.0e-4, 2.0e-3]
"""


@pytest.fixture(scope='module')
def dataset(tmp_path_factory):
    d = tmp_path_factory.mktemp('eval')
    (d / 'spec.yaml').write_text(SPEC)
    assert main(['dataset', str(d / 'spec.yaml'), '--out', str(d / 'ds'), '--workers', '2']) == 0
    return d / 'ds'


def test_every_large_spall_is_found(dataset, capsys):
    capsys.readouterr()
    assert main(['evaluate-dataset', str(dataset), '--json']) == 0
    res = json.loads(capsys.readouterr().out)
    assert res['evaluated'] == 12 and res['skipped_short'] == 0
    by_label = {}
    for s in res['segments_results']:
        by_label.setdefault(s['label'], []).append(s['verdict'])
    assert by_label['outer_race'] == ['outer_race'] * 4
    assert by_label['inner_race'] == ['inner_race'] * 4
    assert by_label['healthy'] == ['healthy'] * 4
    assert res['detection_rate'] == 1.0
    assert res['confusion']['healthy']['healthy'] == 4
    speed = res['tables']['speed set-point (rpm)']
    assert speed['groups'] == ['1800', '2400']
    assert speed['rows']['2400']['inner_race'] == [2, 2]
    assert speed['rows']['1800']['false_alarm'] == [0, 2]


def test_text_report_and_errors(dataset, tmp_path, capsys):
    capsys.readouterr()
    assert main(['evaluate-dataset', str(dataset)]) == 0
    out = capsys.readouterr().out
    assert 'confusion matrix (rows: label, columns: verdict)' in out
    assert 'detection rate (verdict = fault location): 8/8 = 100.0 %' in out
    assert 'detectability map, all fault types: rows spall length (mm), columns speed set-point (rpm)' in out
    assert main(['evaluate-dataset', str(tmp_path)]) == 2
    assert 'no manifest.parquet' in capsys.readouterr().err
    assert main(['evaluate-dataset', str(dataset), '--channel', 'accel_x']) == 2
    assert "no channel 'accel_x'" in capsys.readouterr().err
