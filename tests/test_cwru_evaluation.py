"""The evaluation on the real CWRU drive-end development subset (../shared/data/cwru)."""
import json
from pathlib import Path

import pytest

from bearing_twin.analysis.evaluation import cwru_records, evaluate, format_report

CWRU = Path(__file__).resolve().parents[1].parent / 'shared' / 'data' / 'cwru'
pytestmark = [pytest.mark.slow,          # the analysis of every record of the real subset
              pytest.mark.timeout(300),   # the module's evaluation took 44 s here under load
              pytest.mark.skipif(not (CWRU / 'catalog.csv').is_file(),
                                 reason=f'CWRU development subset not found at {CWRU}')]

# The 50 ms per 1 s of 50 kHz target is a speed figure: `bearing-twin evaluate` prints it (no timed test).
# Measured with DetectorSettings() (docs/analysis.md): floors against regressions, not targets met.
MEASURED_CORRECT = 22
MEASURED_CONFIDENTLY_WRONG = 2   # B007_0, B007_1 (BPFO lines; OR014@6_1's one BPFI line is unconfirmed)
MEASURED_CALLED_HEALTHY = 3      # IR028_0, IR028_1, OR014@6_0; B014_0 and B014_1 are unclear (impulsive)


@pytest.fixture(scope='module')
def records():
    return list(cwru_records(CWRU))


@pytest.fixture(scope='module')
def evaluation(records):
    return evaluate(records)


def test_report_prints_table_confusion_and_counts(evaluation):
    text = format_report(evaluation, 12.3)
    assert 'confusion matrix' in text and 'located' in text and '12.3 ms' in text
    assert 'expected calibration error' in text and 'false alarms' in text
    assert len(evaluation.faults()) == 30 and len(evaluation.healthy()) == 5


def test_no_window_of_the_normal_record_is_called_faulty(evaluation):
    assert evaluation.counts()['healthy_called_faulty'] == 0


def test_no_more_confidently_wrong_than_measured(evaluation):
    assert evaluation.counts()['confidently_wrong'] <= MEASURED_CONFIDENTLY_WRONG


def test_no_more_faults_called_healthy_than_measured(evaluation):
    assert evaluation.counts()['called_healthy'] <= MEASURED_CALLED_HEALTHY


def test_no_regression_of_located_records(evaluation):
    assert evaluation.counts()['correct_location'] >= MEASURED_CORRECT


def test_calibration_is_reported_on_the_development_records(evaluation):
    rows, ece = evaluation.calibration()
    assert sum(r[2] for r in rows) == sum(r.verdict != 'unclear' for r in evaluation.results)
    assert 0.0 <= ece <= 1.0


def test_the_speed_read_from_the_records_agrees_with_their_rpm_variables(records):
    """Where the shaft comb corrects the speed, it lands within 0.1 % of the file's RPM variable (or
    the catalog's nominal speed); on most records it is read (28 of the 30 fault records here)."""
    from bearing_twin.analysis.detector import diagnose
    read = 0
    for name, sig, fs, shaft, geom, label in records:
        if label == 'healthy':
            continue
        sp = diagnose(sig, fs, shaft, geom).details['speed']
        if sp['refined']:
            read += 1
            assert sp['used_hz'] == pytest.approx(shaft, rel=1e-3), name
    assert read >= 26


def _assert_holds(c):
    assert c['correct_location'] >= MEASURED_CORRECT - 2
    assert c['confidently_wrong'] <= MEASURED_CONFIDENTLY_WRONG + 2 and c['healthy_called_faulty'] == 0


def test_a_nameplate_speed_2_percent_high_still_gives_the_verdicts(records):
    """The speed given 2 % off (a nameplate or nominal figure instead of a tachometer): the shaft comb
    puts it back, so the located count and the false-alarm count hold (measured: 22 located and 2 wrong
    places at +2 %, 21 and 3 at -2 %, against 22 and 2 at the right speed)."""
    high = [(n, s, fs, shaft * 1.02, g, lab) for n, s, fs, shaft, g, lab in records]
    _assert_holds(evaluate(high).counts())


def test_a_synchronous_speed_4_percent_high_still_gives_the_verdicts(records):
    """The speed given 4 % high, as the synchronous 1800 rpm of a 4-pole 60 Hz motor running at 1730
    rpm would be: within the +-5 % search, so the shaft comb puts it back (measured: 21 located and 3
    wrong places; 1 located and 19 wrong with a search of +-3 %, the shaft outside it)."""
    high = [(n, s, fs, shaft * 1.04, g, lab) for n, s, fs, shaft, g, lab in records]
    _assert_holds(evaluate(high).counts())


def test_evaluate_cwru_command_with_a_speed_2_percent_low(capsys):
    from bearing_twin.cli.main import main
    assert main(['evaluate-cwru', str(CWRU), '--no-timing', '--json', '--speed-error', '-0.02']) == 0
    out = json.loads(capsys.readouterr().out)
    _assert_holds(out['counts'])
    assert len(out['records']) == 35 and out['timing_ms_per_s_50khz'] is None
    assert main(['evaluate-cwru', str(CWRU), '--speed-error', '0.5']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and '--speed-error' in err[0]


def test_the_verdicts_do_not_depend_on_the_sample_rate(records, evaluation):
    """The 12 kHz fault records resampled to 48 kHz (scipy.signal.resample_poly, a white floor 26 dB
    under the record's RMS standing for the sensor noise a 48 kHz record carries above 6 kHz): the band
    selection, prewhitening and the SES statistics scale with the rate, so nearly all verdicts stay as
    they are, and one moves to another fault family only where two families are significant and the
    confidence says it is nearly a coin's toss (measured: 28 of 30 the same; B021_0 rolling element ->
    inner race at 0.60, the two families 20.6 and 19.9 decades at 48 kHz; OR014@6_1 unclear ->
    healthy)."""
    import numpy as np
    from scipy.signal import resample_poly
    from bearing_twin.analysis.detector import diagnose
    at_12k = {r.name: r.verdict for r in evaluation.results}
    rng = np.random.default_rng(0)
    same, n = 0, 0
    for name, sig, fs, shaft, geom, label in records:
        if label == 'healthy':
            continue
        up = resample_poly(sig, 4, 1)
        up = up + 0.05 * np.std(sig) * rng.standard_normal(up.size)
        d = diagnose(up, 4 * fs, shaft, geom)
        n += 1
        same += d.verdict == at_12k[name]
        pair = (d.verdict, at_12k[name])
        if d.verdict != at_12k[name] and 'healthy' not in pair and 'unclear' not in pair:
            assert all(d.indicators[v]['significant'] for v in pair) and d.confidence < 0.7, name
    assert n == 30 and same >= 26
