"""The analysis on the twin's own bearings: answers known by construction."""
import pytest

from bearing_twin.analysis.evaluation import evaluate
from bearing_twin.analysis.simulated import simulated_records

pytestmark = pytest.mark.slow          # twin runs of every fault type


def test_large_spalls_are_located_and_healthy_runs_stay_healthy():
    """1 mm spalls on both geometries at 600 and 1500 rpm. A damaged ball's impacts pass through the
    load zone once per cage turn, whose modulation puts its cage sidebands of orders 2 and 3 within
    6 dB of 2 x BSF; the 6203 paper bearing's BPFI lies 0.7 % from 2 x BSF + 2 FTF, and its ball faults at
    1500 rpm were called inner race (in `evaluate-simulated`, BPFI 46-67 decades against 2 x BSF at
    41-52) until lines on the multiples of another family's higher sidebands were set aside."""
    ev = evaluate(simulated_records(speeds_rpm=(600.0, 1500.0), lengths_mm=(1.0,), noise_factors=(1.0,),
                                    duration_s=2.0))
    assert len(ev.results) == 2 * 2 * 4
    assert all(r.correct for r in ev.results), [(r.name, r.verdict) for r in ev.results if not r.correct]
    assert ev.counts()['confidently_wrong'] == 0


def test_on_other_rigs_no_healthy_run_is_faulty_and_few_faults_are_called_another():
    """The bearings, speeds and rates of the MFPT, Paderborn, IMS and XJTU-SY rigs, 1 s records: fault
    lines near twice the supply (MFPT's BPFI, 118.9 Hz), near shaft harmonics and near each other's
    sidebands (the 6203's 2 x BSF, 1 % from BPFI - f_shaft; the UER204's BPFI, 0.25 % from 2 x BSF +
    2 FTF). Measured: 43 of 60 located, 7 wrong places, 5 of them at confidence >= 0.5 (the 6203's
    rolling elements), no false alarm; every XJTU-SY fault located (before a line on the multiples of
    another family's higher sidebands were set aside: its rolling elements called inner race in 4 of 4
    at 1.28 s and 2400 rpm, at 0.64-0.96; on the four rigs before it, before the supply-line reading
    and the first-sideband rule: 21 located, 17 wrong at confidence >= 0.5; before a family seen in the
    kurtogram band only needed that band impulsive: 31, 7; the twin's IMS outer races, whose
    near-periodic impacts the cepstrum's whitening flattens, are since unclear)."""
    from bearing_twin.analysis.simulated import OTHER_RIGS, rig_records
    ev = evaluate(rig_records(duration_s=1.0))
    c = ev.counts()
    assert len(ev.results) == len(OTHER_RIGS) * 2 * 9
    assert c['healthy_windows'] == len(OTHER_RIGS) * 2 * 3 and c['healthy_called_faulty'] == 0
    assert c['confidently_wrong'] <= 8
    assert c['correct_location'] >= 40
    mfpt = [r for r in ev.results if r.name.startswith('mfpt') and r.label != 'healthy']
    xjtu = [r for r in ev.results if r.name.startswith('xjtu') and r.label != 'healthy']
    assert all(r.correct for r in xjtu)
    assert all(r.correct for r in mfpt)
