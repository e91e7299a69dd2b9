"""The shaft speed read from the record's own shaft comb: corrects a nominal speed, and refuses the
combs that are not the shaft's (a fault family, another machine)."""
import numpy as np
import pytest
import scipy.signal

from bearing_twin.analysis.detector import DetectorSettings, diagnose
from bearing_twin.analysis.shaft_speed import refine_shaft_speed
from bearing_twin.analysis.synthetic import impulse_train_signal
from bearing_twin.model.bearing_geometry import bearing_by_designation

FS = 20000.0
G = bearing_by_designation('6205')
SHAFT = 25.0
# unbalance, misalignment and looseness: a comb of shaft harmonics, falling with the order
SHAFT_COMB = tuple((k, 2.0 / k ** 0.5) for k in range(1, 41))


def _outer(tones, seed=3, fault='outer_race', **kw):
    return impulse_train_signal(FS, 2.0, G, SHAFT, fault, amplitude=8.0, tones=tones, seed=seed, **kw)


@pytest.mark.parametrize('error', [-0.045, -0.02, -0.01, 0.015, 0.025, 0.04])
def test_a_nominal_speed_is_corrected_from_the_shaft_comb(error):
    s = _outer(SHAFT_COMB)
    d = diagnose(s.signal, FS, SHAFT * (1 + error), G)
    sp = d.details['speed']
    assert sp['refined'] or sp['alternative_hz'] == pytest.approx(SHAFT, rel=2e-4)
    assert d.shaft_hz == pytest.approx(SHAFT, rel=2e-4)
    assert d.verdict == 'outer_race' and d.confidence >= 0.5
    assert d.fault_frequencies_hz['bpfo'] == pytest.approx(G.orders()['bpfo'] * SHAFT, rel=2e-4)


def test_without_the_reading_a_speed_2_percent_low_misses_the_fault():
    s = _outer(SHAFT_COMB)
    d = diagnose(s.signal, FS, SHAFT * 0.98, G, DetectorSettings(speed_search_fraction=0.0))
    assert 'speed' in d.details and not d.details['speed']['refined']
    assert d.shaft_hz == SHAFT * 0.98 and d.verdict != 'outer_race'


def test_the_strongest_shaft_comb_is_read_not_the_strongest_comb():
    """A source 4 % faster than the shaft, given 2 % high, lights its 4th-40th harmonics more strongly
    than the shaft its own; without its 1x-3x it is no shaft's comb, and the shaft's is read."""
    other = tuple((k * SHAFT * 1.04, 6.0) for k in range(4, 41))
    s = _outer(SHAFT_COMB, tone_hz=other)
    d = diagnose(s.signal, FS, SHAFT * 1.02, G)
    assert d.details['speed']['spectrum_comb_hz'] == pytest.approx(SHAFT, rel=2e-4)
    assert d.shaft_hz == pytest.approx(SHAFT, rel=2e-4) and d.verdict == 'outer_race'


@pytest.mark.parametrize('fault', ['outer_race', 'inner_race', 'rolling_element'])
def test_a_fault_family_is_not_taken_for_the_shaft(fault):
    """No shaft harmonics, as in the twin: the fault's lines and sidebands light combs near the shaft
    speed in part only, so the given speed stands."""
    s = _outer((), fault=fault)
    d = diagnose(s.signal, FS, SHAFT, G)
    assert not d.details['speed']['refined'] and d.shaft_hz == SHAFT
    assert d.verdict == fault


def test_another_machines_comb_is_refused_by_the_envelope():
    """A neighbouring machine 1.2 % faster puts the strongest comb in the acceleration spectrum; the
    bursts are modulated by this shaft (an inner-race spall turns with it), so the envelope does not
    support the foreign speed and the given one stands."""
    other = SHAFT * 1.012
    s = _outer((), fault='inner_race', tone_hz=tuple((k * other, 3.0 / k ** 0.5) for k in range(1, 41)))
    d = diagnose(s.signal, FS, SHAFT, G)
    sp = d.details['speed']
    assert sp['spectrum_comb_hz'] == pytest.approx(other, rel=2e-4)
    assert not sp['refined'] and d.shaft_hz == SHAFT and d.verdict == 'inner_race'


def _envelope(lines, df=0.125, top=1000.0, seed=0):
    """An envelope spectrum: a Rayleigh floor (the amplitude of noise) and lines (Hz, times its median)."""
    rng = np.random.default_rng(seed)
    f = np.arange(0.0, top, df)
    a = rng.rayleigh(1.0, f.size)
    for hz, height in lines:
        a[int(round(hz / df))] = height * np.sqrt(2 * np.log(2))
    return f, a


def _refine(envelope, given):
    x = _outer(SHAFT_COMB).signal
    return refine_shaft_speed(x, FS, given, envelope, 0.03, 0.5)


GIVEN = SHAFT * 0.985   # a nominal speed 1.5 % low: the spectrum's shaft comb is at SHAFT


def test_the_envelope_outvotes_the_spectrum_with_a_shaft_comb_on_the_given_speed():
    """The envelope's strongest comb has the 1x, 2x and 3x of a shaft at the given speed, a weaker one
    sits at the spectrum's: two readings of three put the shaft at the given speed."""
    env = _envelope([(k * GIVEN, 4.0) for k in (1, 2, 3, 4)] + [(k * SHAFT, 4.0) for k in (1, 2, 3)])
    sp = _refine(env, GIVEN)
    assert sp.spectrum_hz == pytest.approx(SHAFT, rel=2e-4)
    assert sp.envelope_hz == pytest.approx(GIVEN, rel=2e-3) and not sp.refined and sp.used_hz == GIVEN


def test_one_fault_line_on_the_given_speed_does_not_outvote_the_shaft_comb():
    """The envelope's strongest comb at the given speed is a fundamental and one strong line on its 7th
    harmonic (a fault line: fan-end IR014_1 given as 1750 rpm, 1.4 % low, had such a comb, and was
    called outer race at 0.998): not a shaft's comb, so the spectrum's shaft comb, which the envelope
    supports at half that score, gives the speed."""
    env = _envelope([(GIVEN, 4.0), (7 * GIVEN, 32.0)] + [(k * SHAFT, 4.0) for k in (1, 2, 3, 4)])
    sp = _refine(env, GIVEN)
    assert sp.envelope_hz == pytest.approx(GIVEN, rel=2e-3)
    assert sp.refined and sp.used_hz == pytest.approx(SHAFT, rel=2e-4)


def test_a_shaft_comb_the_envelope_refuses_is_weighed_by_the_fault_lines():
    """The speed given 1.5 % low, and the bursts of another source, modulated at that speed, fill the
    envelope: it does not support the spectrum's shaft comb. Both speeds are then analysed, each at half
    the false-alarm probability, and the fault lines decide: at the given speed no family is
    significant, at the shaft comb's the outer race is (CWRU OR007@12_1: its RPM variable says 1773
    rpm, its shaft comb and its BPFO lines 1797)."""
    s = _outer(SHAFT_COMB)
    t = np.arange(s.signal.size) / FS
    noise = np.random.default_rng(7).standard_normal(t.size)
    band = scipy.signal.sosfilt(scipy.signal.butter(4, [1500, 2500], 'bandpass', fs=FS, output='sos'), noise)
    other = 3.0 * (0.5 + 0.5 * np.cos(2 * np.pi * GIVEN * t)) ** 4 * band / band.std()
    d = diagnose(s.signal + other, FS, GIVEN, G)
    sp = d.details['speed']
    assert not sp['refined'] and sp['alternative_hz'] == pytest.approx(SHAFT, rel=2e-4)
    assert sp['strongest_family_decades']['given'] < d.details['threshold_decades']
    assert d.shaft_hz == pytest.approx(SHAFT, rel=2e-4) and d.verdict == 'outer_race'
    assert any(e.startswith('speed: the spectrum') for e in d.details['evidence'])
    assert d.details['threshold_decades'] > diagnose(s.signal, FS, SHAFT, G).details['threshold_decades']


def test_order_tracked_records_keep_their_measured_speed():
    def prof(t):
        return SHAFT * (1 + 0.05 * t)
    s = _outer(SHAFT_COMB, speed_profile=prof)
    n = s.signal.size
    w = 2 * np.pi * np.array([prof(i / FS) for i in range(n)])
    d = diagnose(s.signal, FS, None, G, speed_signal=w)
    assert d.details['order_tracked'] and 'speed' not in d.details and d.to_dict()['shaft_speed'] is None


def test_search_settings_are_checked():
    with pytest.raises(Exception, match='speed_search_fraction'):
        DetectorSettings(speed_search_fraction=0.5)
    with pytest.raises(Exception, match='speed_support_fraction'):
        DetectorSettings(speed_support_fraction=1.5)
