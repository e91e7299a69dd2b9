"""Which lines a family may count: shaft harmonics placed by the speed's precision, other families'
lines with their first modulation sidebands and the multiples of their first to third sidebands, the
supply's line, and the bands the kurtogram may choose."""
import numpy as np
import pytest

from bearing_twin.analysis.detector import DetectorSettings, diagnose
from bearing_twin.analysis.indicators import (FAULT_TYPES, SIDEBAND_ORDERS, electrical_supply_hz,
                                              family_evidence, other_lines)
from bearing_twin.analysis.synthetic import impulse_train_signal
from bearing_twin.model.bearing_geometry import bearing_by_designation, fault_frequencies, fault_lines

G3 = bearing_by_designation('6203')
SHAFT = 30.0


def _spectrum_with_lines(lines_hz, seconds=10.0, top_hz=900.0, seed=0):
    """An SES-like amplitude spectrum on the grid of a record of `seconds`: exponential-power noise
    bins (a spectrum without cyclostationarity) and the given lines 30 dB over the floor."""
    rng = np.random.default_rng(seed)
    freq = np.arange(0.0, top_hz, 1.0 / seconds)
    amp = np.sqrt(rng.exponential(1.0, freq.size))
    for f in lines_hz:
        amp[int(round(f * seconds))] = np.sqrt(1000.0)
    return freq, amp


def test_a_family_just_off_the_shaft_harmonics_counts_where_the_speed_was_read_from_the_record():
    """A 6203's BPFI is 4.95 shaft orders and slip raises it: here at 4.97, 0.6 % below 5x, 10x, 15x,
    20x shaft (0.9 to 3.6 Hz at 1800 rpm, 9 to 36 bins of a 10 s record). With the speed read from the
    record's own comb (to 0.2 %) the lines are told from shaft lines and count; with a speed only given
    (to 1 %) they cannot be."""
    freq, amp = _spectrum_with_lines([k * 4.97 * SHAFT for k in range(1, 5)])
    s = DetectorSettings()
    read = family_evidence(freq, amp, G3, SHAFT, s, 900.0, speed_error_fraction=0.002)['inner_race']
    given = family_evidence(freq, amp, G3, SHAFT, s, 900.0)['inner_race']
    assert read.n_own >= 3 and read.log_p_own < np.log(1e-20)   # (4 BPFI is 0.8 % from 5 x 2BSF)
    assert given.n_own == 0 and given.log_p_own == 0.0


def test_a_line_on_a_shaft_harmonic_never_counts_however_precise_the_speed():
    """A line one bin from 5x shaft (a shaft line) does not count even where the speed is read to
    0.01 %: two bins is as close as the record's resolution places a line."""
    freq, amp = _spectrum_with_lines([k * 5 * SHAFT + 0.1 for k in range(1, 5)])
    ev = family_evidence(freq, amp, G3, SHAFT, DetectorSettings(), 900.0, speed_error_fraction=1e-4)
    assert ev['inner_race'].n_own == 0


def test_another_familys_lines_and_first_sidebands_do_not_count():
    """Another family's harmonics and their first modulation sidebands (shaft rate around the races'
    lines, cage rate around 2 x BSF) are lines this family could be taken for; the second sidebands
    are not excluded: 1 % windows around five lines per harmonic of each other family would block a
    third of the spectrum (on the twin's sweep 16 of 288 faults were no longer located)."""
    ff = fault_frequencies(G3, SHAFT)
    lines = {t: fault_lines(G3, SHAFT, t, 4) for t in FAULT_TYPES}
    others = other_lines(lines, ff, SHAFT, 'rolling_element', 800.0)
    for m in (1, 2, 3):
        for k in (-1, 0, 1):
            assert np.min(np.abs(others - (m * ff['bpfi'] + k * SHAFT))) < 1e-9
            assert np.min(np.abs(others - (m * ff['bpfo'] + k * SHAFT))) < 1e-9
    assert np.min(np.abs(others - (2 * ff['bpfi'] - 2 * SHAFT))) > 1.0
    own = 2 * ff['bsf']
    assert np.min(np.abs(others - own)) > 0.01 * own   # not its own lines


def test_the_kurtogram_does_not_choose_a_band_below_the_resonances_that_impacts_ring():
    """Impacts ringing a 600 Hz mode only: the kurtogram's band starts at band_sum_lowest_hz (below it
    shaft, electrical and gear harmonics dominate a real machine), and the fault is still found in the
    whole band."""
    g = bearing_by_designation('6205')
    sig = impulse_train_signal(12000.0, 2.0, g, 29.95, 'outer_race', amplitude=20.0, resonance_hz=600.0,
                               seed=3)
    d = diagnose(sig.signal, 12000.0, 29.95, g)
    assert d.details['kurtogram']['band_hz'][0] >= DetectorSettings().band_sum_lowest_hz
    assert d.verdict == 'outer_race'


def _sinc_line_spectrum(line_hz, seconds=1.0, top_hz=900.0, seed=0):
    """The unwindowed amplitude spectrum of a record of `seconds` holding a sinusoid at line_hz 40 dB
    over an exponential-power noise floor: the line's bins fall off as |sinc|."""
    rng = np.random.default_rng(seed)
    freq = np.arange(0.0, top_hz, 1.0 / seconds)
    line = 100.0 * np.abs(np.sinc((freq - line_hz) * seconds))
    return freq, np.sqrt(rng.exponential(1.0, freq.size)) + line


def test_a_fault_line_beside_twice_the_supply_is_not_read_as_the_supply():
    """The MFPT rig's BPFI at 25 Hz is 118.9 Hz, 1.1 Hz from 2 x 60 Hz. In a 1 s record (1 Hz bins) its
    peak bin, 119 Hz, lies inside the window searched around 120 Hz, which is at least a bin wide on
    either side; read between its two highest bins the line sits at 118.9 Hz, outside the grid's 0.4 %
    (120 +- 0.48 Hz), and is not the supply's. A line at 120.2 Hz is (the supply read to the bin)."""
    s = DetectorSettings()
    assert electrical_supply_hz(*_sinc_line_spectrum(118.9), s, 12.5) == 0.0
    assert electrical_supply_hz(*_sinc_line_spectrum(120.2), s, 12.5) == pytest.approx(60.0)
    assert electrical_supply_hz(*_sinc_line_spectrum(100.3), s, 12.5) == pytest.approx(50.0)


def test_harmonics_on_the_multiples_of_another_familys_first_sideband_count_only_without_its_harmonics():
    """A 6203's 2 x BSF (3.99 shaft orders) is 1 % from BPFI - f_shaft (3.95): a rolling element's
    fundamental found there has its k-th harmonic on k BPFI - k f_shaft, the k-th sideband of BPFI's
    k-th harmonic, which an inner race whose impacts change sharply around the load zone carries as
    strongly as its first. Beside BPFI's harmonics those lines are as likely the inner race's and do not
    count for the rolling element; without them they do."""
    ff = fault_frequencies(G3, SHAFT)
    side = ff['bpfi'] - SHAFT
    s = DetectorSettings()
    multiples = [k * side for k in range(1, 5)]
    with_carriers = family_evidence(*_spectrum_with_lines(multiples + [k * ff['bpfi'] for k in range(1, 5)]),
                                    G3, SHAFT, s, 900.0)['rolling_element']
    alone = family_evidence(*_spectrum_with_lines(multiples), G3, SHAFT, s, 900.0)['rolling_element']
    assert abs(alone.found_hz - side) < 0.2 and alone.ambiguous[0]     # BPFI - f_shaft itself
    assert alone.n_own >= 2 and alone.log_p_own < np.log(1e-20)    # (4 x: also BPFI x 3 + f_shaft)
    assert with_carriers.n_own == 0 and with_carriers.log_p_own == 0.0


@pytest.mark.parametrize('bearing, shaft, fault, order', [('UER204', 40.0, 'inner_race', 2),
                                                     ('6205', 25.0, 'outer_race', -3)])
def test_harmonics_on_the_multiples_of_a_rolling_elements_higher_sidebands_count_only_without_its_harmonics(
        bearing, shaft, fault, order):
    """The load zone sets each impact's strength, so a rolling element's cage sidebands of orders 2 and 3
    stand near 2 x BSF (SIDEBAND_ORDERS). An XJTU-SY UER204's BPFI is 0.25 % from 2 x BSF + 2 FTF, a
    6205's BPFO 1.9 % from 2 x BSF - 3 FTF (inside its slip window): lines on k (2 x BSF + order x FTF)
    beside 2 x BSF's harmonics are as likely the rolling element's and do not count for the race;
    without them they do."""
    g = bearing_by_designation(bearing)
    ff = fault_frequencies(g, shaft)
    side = 2 * ff['bsf'] + order * ff['ftf']
    expected = ff['bpfi'] if fault == 'inner_race' else ff['bpfo']
    assert abs(side - expected) < 0.02 * expected
    s = DetectorSettings()
    multiples = [k * side for k in range(1, 5)]
    carriers = [k * 2 * ff['bsf'] for k in range(1, 5)]
    with_carriers = family_evidence(*_spectrum_with_lines(multiples + carriers, top_hz=1000.0), g, shaft, s,
                                    1000.0)
    alone = family_evidence(*_spectrum_with_lines(multiples, top_hz=1000.0), g, shaft, s, 1000.0)
    assert abs(alone[fault].found_hz - side) < 0.2
    assert alone[fault].n_own >= 2 and alone[fault].log_p_own < np.log(1e-20)
    assert with_carriers[fault].n_own == 0 and with_carriers[fault].log_p_own == 0.0
    assert with_carriers['rolling_element'].n_own >= 1


def _stribeck_sidebands_db(eps, orders=4):
    """Each side's sideband of order 1..orders of the squared envelope of impacts whose strength follows
    Stribeck's load q = (1 - (1 - cos psi) / (2 eps))^1.5 round the cage or shaft turn, dB re the
    carrier: the Fourier coefficient of q^2 over its mean."""
    psi = np.linspace(-np.pi, np.pi, 200001)
    m = np.clip(1.0 - (1.0 - np.cos(psi)) / (2.0 * eps), 0.0, None) ** 3.0
    mean = np.trapezoid(m, psi)
    return [20 * np.log10(abs(np.trapezoid(m * np.cos(n * psi), psi)) / mean) for n in range(1, orders + 1)]


def test_the_sideband_orders_a_load_zone_makes_as_strong_as_half_its_carrier():
    """SIDEBAND_ORDERS is derived: the orders whose sideband stands within 6 dB of the carrier for a load
    zone between +-90 deg (zero clearance) and +-60 deg (a clearance), and none beyond."""
    zero, clear = _stribeck_sidebands_db(0.5), _stribeck_sidebands_db(0.25)
    assert np.allclose(zero, [-1.1, -4.4, -10.6, -21.3], atol=0.05)
    assert np.allclose(clear, [-0.5, -2.1, -4.8, -8.9], atol=0.05)
    within = [n for n in range(1, 5) if max(zero[n - 1], clear[n - 1]) >= -6.0]
    assert within == list(range(1, SIDEBAND_ORDERS + 1))
    # a non-negative modulation never makes a sideband stronger than its carrier
    assert max(_stribeck_sidebands_db(0.05)) < 0.0
