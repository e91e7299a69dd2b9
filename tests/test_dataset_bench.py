"""`bearing-twin bench-dataset` on a tiny sweep: the figures it reports exist and are consistent."""
import json

import pytest

from bearing_twin.cli.main import main

pytestmark = pytest.mark.slow          # runs the dataset benchmark


def test_bench_reports_runs_per_hour_and_scaling(capsys):
    assert main(['bench-dataset', '--runs', '2', '--duration', '0.1', '--workers', '1,2', '--no-dask',
                 '--json']) == 0
    fig = json.loads(capsys.readouterr().out)
    assert set(fig['local']) == {'1', '2'}
    for f in fig['local'].values():
        assert f['failed'] == 0 and f['runs_per_hour'] > 0
        assert abs(2 / f['wall_s'] * 3600 - f['runs_per_hour']) < 0.01 * f['runs_per_hour'] + 1
    assert fig['scaling']['workers'] == 2 and fig['scaling']['speedup'] > 0
    assert fig['dask'] is None


def test_bench_refuses_bad_counts(capsys):
    assert main(['bench-dataset', '--workers', '0']) == 2
    assert '--workers' in capsys.readouterr().err
