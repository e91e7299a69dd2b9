"""`bearing-twin bench-calibrate`: bad worker counts are refused with the reason."""
import pytest

from bearing_twin.cli.main import main


@pytest.mark.parametrize('jobs', ['0', 'two', ''])
def test_bad_worker_counts_are_refused(jobs, capsys):
    assert main(['bench-calibrate', '--jobs', jobs]) == 2
    err = capsys.readouterr().err
    assert '--jobs' in err and len(err.strip().splitlines()) == 1, err
