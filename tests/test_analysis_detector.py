"""The detector's verdicts on synthetic records, its limits, velocity and ISO zone."""
import json

import numpy as np
import pytest

from bearing_twin.analysis.detector import DetectorSettings, diagnose, minimum_duration_s
from bearing_twin.analysis.envelope import band_analytic, squared_envelope_spectrum
from bearing_twin.analysis.evaluation import evaluate
from bearing_twin.analysis.indicators import family_evidence
from bearing_twin.analysis.prewhitening import cepstrum_prewhiten
from bearing_twin.analysis.synthetic import impulse_train_signal
from bearing_twin.analysis.velocity import iso_zone, velocity_rms_mm_s
from bearing_twin.errors import UserError
from bearing_twin.model.bearing_geometry import bearing_by_designation, fault_frequencies

FS = 20000.0
G = bearing_by_designation('6205')
G3 = bearing_by_designation('6203')


# The 6203's 2 x BSF is 3.99 shaft orders, 0.3 % from the 4th shaft harmonic: its ball-fault lines
# cannot be told from shaft lines by frequency, so the detector (rightly) does not count them.
@pytest.mark.parametrize('fault, geom, shaft', [
    ('outer_race', G, 25.0), ('inner_race', G, 25.0), ('rolling_element', G, 25.0),
    ('outer_race', G3, 40.0), ('inner_race', G3, 40.0), ('rolling_element', G, 12.0)])
def test_each_fault_is_located_with_gear_tone_and_noise(fault, geom, shaft):
    s = impulse_train_signal(FS, 2.0, geom, shaft, fault, amplitude=8.0, tone_hz=((1800.0, 5.0),), seed=4)
    d = diagnose(s.signal, FS, shaft, geom)
    assert d.verdict == fault
    assert d.confidence >= 0.5
    found = d.indicators[fault]['found_hz']
    assert found == pytest.approx(s.fault_hz, rel=0.01)


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_cage_lines_alone_do_not_decide_a_rolling_element(seed):
    """Impacts so irregular (interval jitter 45 % of a period) that no 2 x BSF line stands out, but
    modulated at the cage frequency as the ball crosses the load zone: FTF and its harmonics stand
    far over the floor, but healthy bearings show cage modulation too, so they are reported as
    support and the verdict is not rolling_element. The same jitter on race faults leaves no cage line
    (every ball meets an outer-race spall alike)."""
    def full_band_cage(x):
        f, a = squared_envelope_spectrum(cepstrum_prewhiten(x, FS), FS, None, 750.0)
        return family_evidence(f, a, G, 25.0, DetectorSettings(), 750.0)['rolling_element']

    s = impulse_train_signal(FS, 2.0, G, 25.0, 'rolling_element', amplitude=8.0, slip_fraction=0.45,
                             seed=seed)
    ev = full_band_cage(s.signal)
    assert ev.cage[0].db > 15.0 and ev.cage[0].found_hz == pytest.approx(25.0 * 0.39828, rel=0.02)
    d = diagnose(s.signal, FS, 25.0, G)
    assert not d.indicators['rolling_element']['significant']
    assert d.verdict != 'rolling_element'
    for fault in ('outer_race', 'inner_race'):
        s = impulse_train_signal(FS, 2.0, G, 25.0, fault, amplitude=8.0, slip_fraction=0.45, seed=seed)
        assert full_band_cage(s.signal).cage[0].db < 10.0
        assert diagnose(s.signal, FS, 25.0, G).verdict != 'rolling_element'


def test_inner_race_sidebands_at_shaft_frequency_are_reported():
    s = impulse_train_signal(FS, 2.0, G, 25.0, 'inner_race', amplitude=8.0, seed=5)
    d = diagnose(s.signal, FS, 25.0, G)
    sb = d.indicators['inner_race']['sidebands']
    assert max(x['decades'] for x in sb) > d.details['threshold_decades']
    assert d.indicators['inner_race']['support_decades'] > d.details['threshold_decades']
    assert sb[0]['harmonic'] == 1


def test_healthy_noise_and_tones_are_healthy():
    for seed in range(3):
        s = impulse_train_signal(FS, 2.0, G, 25.0, 'healthy', tone_hz=((1800.0, 5.0), (3.6 * 25, 2.0)),
                                 seed=seed)
        d = diagnose(s.signal, FS, 25.0, G)
        assert d.verdict == 'healthy'


def test_a_discrete_line_at_bpfo_without_impacts_is_not_a_fault():
    # A pure tone at BPFO (e.g. varying compliance) has no impulsive envelope.
    s = impulse_train_signal(FS, 2.0, G, 25.0, 'healthy', tones=((G.orders()['bpfo'], 5.0),), seed=2)
    assert diagnose(s.signal, FS, 25.0, G).verdict == 'healthy'


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_lines_of_modulated_noise_in_one_band_only_are_not_a_location(seed):
    """Gaussian noise in 4.3-4.7 kHz, its amplitude modulated by 50 % at BPFI, on white noise (12 kHz,
    6205 at 1770 rpm): BPFI's lines stand 12-16 decades out in the kurtogram's band and nowhere else,
    and that band is no more impulsive than modulated noise can be. Unconfirmed: unclear, where a
    location needs the family in a second spectrum or impacts in its band (these seeds are the ones
    whose kurtogram picks the modulated band)."""
    fs, shaft, n = 12000.0, 29.5, 48000
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    band = band_analytic(rng.standard_normal(n), fs, (4300.0, 4700.0)).real
    bpfi = fault_frequencies(G, shaft)['bpfi']
    x = rng.standard_normal(n) + 0.25 * band / band.std() * (1 + 0.5 * np.cos(2 * np.pi * bpfi * t))
    d = diagnose(x, fs, shaft, G)
    assert d.indicators['inner_race']['significant']
    assert d.details['confidence_inputs']['consistency'] == pytest.approx(1 / 3, abs=1e-3)
    assert d.verdict == 'unclear'
    assert not d.details['confirmation']['impulsive']
    assert any('not confirmed' in e for e in d.to_dict()['evidence'])


def test_two_equal_faults_are_both_reported_and_the_confidence_falls():
    """Spalls on both races: both families are significant and the evidence names both; the verdict
    names the stronger (or is unclear) with less confidence than either fault alone gets."""
    a = impulse_train_signal(FS, 2.0, G, 25.0, 'outer_race', amplitude=6.0, seed=6)
    b = impulse_train_signal(FS, 2.0, G, 25.0, 'inner_race', amplitude=6.0, seed=7, noise_rms=0.0, tones=())
    d = diagnose(a.signal + b.signal, FS, 25.0, G)
    assert d.indicators['outer_race']['significant'] and d.indicators['inner_race']['significant']
    assert any('also significant' in e for e in d.to_dict()['evidence'])
    assert d.verdict in ('outer_race', 'inner_race', 'unclear')
    b_in_noise = b.signal + np.random.default_rng(7).standard_normal(a.signal.size)
    alone = min(diagnose(a.signal, FS, 25.0, G).confidence, diagnose(b_in_noise, FS, 25.0, G).confidence)
    if d.verdict != 'unclear':
        assert d.confidence < alone


def test_weak_fault_in_noise_is_not_confidently_wrong():
    s = impulse_train_signal(FS, 2.0, G, 25.0, 'outer_race', amplitude=0.5, noise_rms=2.0, seed=8)
    d = diagnose(s.signal, FS, 25.0, G)
    assert d.verdict in ('outer_race', 'unclear', 'healthy')


def test_order_tracking_rescues_a_speed_ramp():
    def prof(t):
        return 20.0 + 10.0 * t
    s = impulse_train_signal(FS, 2.0, G, None, 'outer_race', amplitude=8.0, speed_profile=prof, seed=1)
    speed = 2 * np.pi * (20.0 + 10.0 * np.arange(s.signal.size) / FS)
    assert diagnose(s.signal, FS, s.shaft_hz, G).verdict != 'outer_race'
    d = diagnose(s.signal, FS, None, G, speed_signal=speed)
    assert d.verdict == 'outer_race' and d.details['order_tracked']


def test_too_short_record_is_refused():
    need = minimum_duration_s(25.0, G)
    assert 0.1 < need < 1.0
    s = impulse_train_signal(FS, need * 0.9, G, 25.0, 'outer_race', seed=0)
    with pytest.raises(ValueError, match='shorter'):
        diagnose(s.signal, FS, 25.0, G)


def test_a_rate_too_low_for_the_fault_lines_is_refused():
    """The envelope needs a band that passes n_harmonics of the fastest fault frequency (BPFI or
    2 x BSF) below the kurtogram's top: at 25 Hz shaft speed the 6205's BPFI is 135 Hz, four
    harmonics 541 Hz; 1000 Hz sampling leaves 450 Hz, 1500 Hz leaves 675 Hz."""
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match='sampling rate 1000 Hz is too low'):
        diagnose(rng.standard_normal(20000), 1000.0, 25.0, G)
    assert diagnose(rng.standard_normal(30000), 1500.0, 25.0, G).verdict == 'healthy'


def test_minimum_duration_grows_as_speed_falls():
    assert minimum_duration_s(5.0, G) == pytest.approx(6 * minimum_duration_s(30.0, G))


def test_deterministic_and_json_serialisable():
    s = impulse_train_signal(FS, 1.0, G, 25.0, 'inner_race', amplitude=8.0, seed=9)
    d1 = diagnose(s.signal, FS, 25.0, G).to_dict()
    d2 = diagnose(s.signal, FS, 25.0, G).to_dict()
    text = json.dumps(d1)
    assert text == json.dumps(d2)
    for key in ('verdict', 'confidence', 'shaft_hz', 'fault_frequencies_hz', 'band_hz', 'indicators',
                'velocity_rms_mm_s', 'iso_zone'):
        assert key in d1
    assert set(d1['fault_frequencies_hz']) == {'bpfo', 'bpfi', 'bsf', 'ftf'}
    assert 0.0 <= d1['confidence'] <= 1.0


def test_velocity_rms_of_a_known_sine():
    # a = A sin(2 pi f t) -> v amplitude A / (2 pi f); RMS = that / sqrt 2
    f, A = 100.0, 10.0
    t = np.arange(int(FS)) / FS
    v = velocity_rms_mm_s(A * np.sin(2 * np.pi * f * t), FS)
    assert v == pytest.approx(A / (2 * np.pi * f) / np.sqrt(2) * 1e3, rel=1e-3)
    # outside the 10-1000 Hz band: not counted
    assert velocity_rms_mm_s(A * np.sin(2 * np.pi * 3000.0 * t), FS) < 1e-3 * v


def test_iso_zones_and_groups():
    assert iso_zone(1.0) == 'A' and iso_zone(2.0) == 'B' and iso_zone(3.0) == 'C' and iso_zone(5.0) == 'D'
    assert iso_zone(3.0, 'group1_flexible') == 'A'
    with pytest.raises(UserError, match='group'):
        iso_zone(1.0, 'group9')


def test_evaluate_takes_any_labelled_records():
    recs = []
    for i, fault in enumerate(['outer_race', 'inner_race', 'rolling_element', 'healthy']):
        s = impulse_train_signal(FS, 1.0, G, 25.0, fault, amplitude=8.0, seed=i)
        recs.append((fault, s.signal, FS, 25.0, G, fault))
    ev = evaluate(recs)
    c = ev.counts()
    assert c['correct_location'] == 3 and c['healthy_called_faulty'] == 0
    assert ev.confusion()['healthy']['healthy'] == 1


@pytest.mark.parametrize('kwargs, words', [
    (dict(pfa=0.0), 'detector.pfa'),
    (dict(pfa=0.9), 'detector.pfa'),
    (dict(n_harmonics=0), 'detector.n_harmonics'),
    (dict(machine_group='group9'), 'detector.machine_group'),
    (dict(velocity_band_hz=(1000.0, 10.0)), 'detector.velocity_band_hz'),
    (dict(slip_fraction=float('nan')), 'detector.slip_fraction'),
])
def test_bad_detector_settings_are_refused_with_their_name(kwargs, words):
    from bearing_twin.analysis.detector import DetectorSettings
    from bearing_twin.errors import UserError
    with pytest.raises(UserError, match=words):
        DetectorSettings(**kwargs)
