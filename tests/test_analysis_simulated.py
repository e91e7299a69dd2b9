"""The analysis on the twin's own bearings: answers known by construction."""
import pytest

from bearing_twin.analysis.evaluation import evaluate
from bearing_twin.analysis.simulated import simulated_records

pytestmark = pytest.mark.slow          # twin runs of every fault type


def test_large_race_spalls_are_located_and_healthy_runs_stay_healthy():
    ev = evaluate(simulated_records(speeds_rpm=(600.0, 1500.0), lengths_mm=(1.0,), noise_factors=(1.0,),
                                    duration_s=2.0))
    by_label = {}
    for r in ev.results:
        by_label.setdefault(r.label, []).append(r)
    assert len(ev.results) == 2 * 2 * 4
    assert all(r.verdict == 'healthy' for r in by_label['healthy'])
    assert all(r.correct for r in by_label['outer_race'] + by_label['inner_race'])
    # ball faults: a damaged ball strikes both races, so the inner race's family can lead (6203_paper at
    # 1500 rpm: BPFI 60 decades, 2 x BSF 47); half are located, none is called healthy
    assert all(r.verdict != 'healthy' for r in by_label['rolling_element'])
    assert sum(r.correct for r in by_label['rolling_element']) >= 2
    assert ev.counts()['confidently_wrong'] <= 2


def test_on_other_rigs_no_healthy_run_is_faulty_and_few_faults_are_called_another():
    """The bearings, speeds and rates of the MFPT, Paderborn and IMS rigs, 1 s records: fault lines near
    twice the supply (MFPT's BPFI, 118.9 Hz), near shaft harmonics and near each other's sidebands (the
    6203's 2 x BSF, 1 % from BPFI - f_shaft). Measured: 29 of 48 located, 7 wrong places, 5 of them at
    confidence >= 0.5 (the 6203's rolling elements), no false alarm (before the supply-line reading and
    the sideband-multiple rule: 21, 17 wrong at confidence >= 0.5; before a family seen in the
    kurtogram band only needed that band impulsive: 31, 7; the twin's IMS outer races, whose
    near-periodic impacts the cepstrum's whitening flattens, are since unclear)."""
    from bearing_twin.analysis.simulated import OTHER_RIGS, rig_records
    ev = evaluate(rig_records(duration_s=1.0))
    c = ev.counts()
    assert len(ev.results) == len(OTHER_RIGS) * 2 * 9
    assert c['healthy_windows'] == len(OTHER_RIGS) * 2 * 3 and c['healthy_called_faulty'] == 0
    assert c['confidently_wrong'] <= 8
    assert c['correct_location'] >= 27
    mfpt = [r for r in ev.results if r.name.startswith('mfpt') and r.label != 'healthy']
    assert all(r.correct for r in mfpt)
