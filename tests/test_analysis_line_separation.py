"""Which lines a family may count: shaft harmonics placed by the speed's precision, other families'
lines with their first modulation sidebands, and the bands the kurtogram may choose."""
import numpy as np

from bearing_twin.analysis.detector import DetectorSettings, diagnose
from bearing_twin.analysis.indicators import FAULT_TYPES, family_evidence, other_lines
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
