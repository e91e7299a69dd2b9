"""The fit on records whose parameters are known: the twin's own output with a chosen transmission path
and background is fitted back (tolerances stated per test), and the post-sensor path the configuration
adds is deterministic and chunking-invariant."""
import math

import numpy as np
import pytest

from bearing_twin.calibration import features as F
from bearing_twin.calibration.background import background_psd, fit_background
from bearing_twin.calibration.equalizer import fit_equalizer
from bearing_twin.calibration.fit import simulate, synthesize, twin_data, _fault_entry
from bearing_twin.calibration.path import fit_path
from bearing_twin.errors import UserError
from bearing_twin.model.config import load_config
from bearing_twin.model.transmission import BackgroundParams, Mode, PathParams, path_response
from bearing_twin.model.twin import Twin

FS = 12000.0
SHAFT_HZ = 1796 / 60
TRUE_PATH = PathParams(direct_gain=2.0, modes=(Mode(2600.0, 0.04, 300.0), Mode(3700.0, 0.06, 150.0)))
TRUE_BG = BackgroundParams(shaft_lines_m_s2=(0.08, 0.03, 0.0, 0.01), supply_lines_m_s2=(),
                           band_centres_hz=(100.0, 251.189, 630.957, 1584.893, 3981.072),
                           band_rms_m_s2=(0.05, 0.08, 0.1, 0.12, 0.06))


@pytest.fixture(scope='module')
def ring():
    data = twin_data('6205', SHAFT_HZ, FS, _fault_entry('outer_race', 'rectangular', 0.3e-3, 270.0))
    return simulate(data, 8.0)


def test_path_recovered_from_the_twins_own_output(ring):
    """Frequencies within 2 %, damping and gains within 25 %, from the PSD of path(twin) + background."""
    y = synthesize(ring, TRUE_PATH, TRUE_BG, FS)
    f, py = F.psd(y, FS, 5.0)
    _, pa = F.psd(ring['accel_y'], FS, 5.0)
    fit = fit_path(f, py, pa, background_psd(TRUE_BG, f, FS), FS, min_bin_hz=2 * 107.4)
    big = sorted(fit.path.modes, key=lambda m: -m.gain)[:2]
    for true in TRUE_PATH.modes:
        m = min(big, key=lambda m: abs(m.frequency_hz - true.frequency_hz))
        assert m.frequency_hz == pytest.approx(true.frequency_hz, rel=0.02)
        assert m.damping_ratio == pytest.approx(true.damping_ratio, rel=0.25)
        assert m.gain == pytest.approx(true.gain, rel=0.25)
    assert fit.residual_db < 1.5


def test_the_fits_per_mode_caches_give_the_uncached_results_bit_for_bit():
    """A fit evaluates paths that differ in one mode at a time; the per-mode caches it keeps (response
    on the bins, output on the kurtosis excerpt) give exactly what evaluating every mode anew gives,
    also once old entries have been dropped from a small cache."""
    from bearing_twin.calibration.path import modes_output
    from bearing_twin.model.transmission import ModeCache
    rng = np.random.default_rng(0)
    f = np.linspace(100.0, 4800.0, 900)
    z = np.exp(-2j * math.pi * f / FS)
    x = rng.normal(size=3000)
    responses, outputs = ModeCache(size=4), ModeCache(size=4)
    modes = [Mode(2600.0, 0.04, 300.0), Mode(3700.0, 0.06, 150.0), Mode(900.0, 0.1, 20.0)]
    for step in range(12):
        i = step % 3
        m = modes[i]
        modes[i] = Mode(m.frequency_hz * (1 + 1e-4 * (step % 2)), m.damping_ratio, m.gain * 1.01)
        path = PathParams(direct_gain=2.0 + step, modes=tuple(modes))
        assert np.array_equal(path_response(path, f, FS, z, responses), path_response(path, f, FS, z))
        assert np.array_equal(modes_output(path, x, FS, outputs), modes_output(path, x, FS))


def test_a_resonance_sharper_than_the_damping_bound_is_kept_at_the_bound(ring):
    """A housing mode of 0.4 % damping (below the fit's 1 % bound): the mode is kept, at the bound and
    within 2 % of its frequency, and reported; dropping it would leave the resonance unfitted."""
    sharp = PathParams(direct_gain=2.0, modes=(Mode(3400.0, 0.004, 3000.0),))
    y = synthesize(ring, sharp, TRUE_BG, FS)
    f, py = F.psd(y, FS, 5.0)
    _, pa = F.psd(ring['accel_y'], FS, 5.0)
    fit = fit_path(f, py, pa, background_psd(TRUE_BG, f, FS), FS, min_bin_hz=2 * 107.4)
    m = min(fit.path.modes, key=lambda m: abs(m.frequency_hz - 3400.0))
    assert m.frequency_hz == pytest.approx(3400.0, rel=0.02)
    assert m.damping_ratio == pytest.approx(0.01, rel=1e-3)
    assert (m.frequency_hz, m.damping_ratio) in fit.damping_at_bound
    assert fit.residual_db < 3.0


def test_equalizer_band_has_its_gain_at_its_centre_and_none_far_away():
    for gain in (-15.0, 6.0):
        eq = PathParams(equalizer_centres_hz=(1000.0,), equalizer_gains_db=(gain,))
        h = 20 * np.log10(np.abs(path_response(eq, np.array([1000.0, 1000 * 2 ** (1 / 6), 100.0, 5000.0]),
                                               FS)))
        assert h[0] == pytest.approx(gain, abs=1e-9)
        assert h[1] == pytest.approx(gain / 2, abs=0.1 * abs(gain))    # half the gain at the band edge
        assert np.all(np.abs(h[2:]) < 0.05 * abs(gain))


@pytest.fixture(scope='module')
def shaped(ring):
    """The twin's output through a path whose response is also shaped at 1/3-octave resolution (12 dB
    down from 100 to 316 Hz, 6 dB up at 630-800 Hz, as a frame's response between its modes can be),
    its PSDs and the path's modes fitted to it: (y, f, p_record, p_twin, p_background, modes)."""
    centres = tuple(10 ** (n / 10) for n in range(20, 37))
    gains = tuple(-12.0 if c < 350 else 6.0 if 600 < c < 850 else 0.0 for c in centres)
    path = PathParams(direct_gain=2.0, modes=TRUE_PATH.modes, equalizer_centres_hz=centres,
                      equalizer_gains_db=gains)
    y = synthesize(ring, path, TRUE_BG, FS)
    f, py = F.psd(y, FS, 5.0)
    _, pa = F.psd(ring['accel_y'], FS, 5.0)
    p_bg = background_psd(TRUE_BG, f, FS)
    return y, f, py, pa, p_bg, fit_path(f, py, pa, p_bg, FS, min_bin_hz=2 * 107.4).path


def test_equalizer_restores_band_levels_the_modes_cannot_reach(ring, shaped):
    """Through the shaped path the modes alone leave bands more than 3 dB off; with the fitted
    equaliser every band lies within 1 dB of the record's."""
    y, f, py, pa, p_bg, modes_only = shaped
    with_eq = fit_equalizer(f, py, pa, modes_only, p_bg, FS)
    _, rec = F.third_octave_levels(y, FS)
    _, l0 = F.third_octave_levels(synthesize(ring, modes_only, TRUE_BG, FS), FS)
    _, l1 = F.third_octave_levels(synthesize(ring, with_eq, TRUE_BG, FS), FS)
    assert np.max(np.abs(l0 - rec)) > 3.0
    assert np.max(np.abs(l1 - rec)) < 1.0
    assert with_eq.modes == modes_only.modes


def test_equalizer_keeps_the_records_kurtosis_where_asked(ring, shaped):
    """The same shaped path, and a record whose impacts are diluted (its kurtosis a fifth below what the
    twin shows through that path, as broadband vibration the twin lacks would make it): with the
    kurtosis residual the equalised twin's kurtosis moves most of the way to the record's (measured:
    +25 % off without it, +7 % with it), and its band levels stay within 1.5 dB."""
    from scipy.signal import sosfilt
    from bearing_twin.calibration.path import kurtosis_with_background, modes_output
    from bearing_twin.model.transmission import equalizer_sos
    y, f, py, pa, p_bg, modes_only = shaped
    bg_var = float(np.sum(p_bg) * (f[1] - f[0]))
    excerpt = modes_output(modes_only, ring['accel_y'][:int(FS)], FS)

    def kurt(path):
        return kurtosis_with_background(sosfilt(equalizer_sos(path, FS), excerpt), bg_var)

    plain = fit_equalizer(f, py, pa, modes_only, p_bg, FS)
    target = 0.8 * kurt(plain)
    kept = fit_equalizer(f, py, pa, modes_only, p_bg, FS, kurtosis=(excerpt, target, bg_var))
    off_plain, off_kept = (abs(math.log(kurt(p) / target)) for p in (plain, kept))
    print(f'kurtosis off by {off_plain:.3f} (ln) without the residual, {off_kept:.3f} with it')
    assert off_kept < 0.4 * off_plain
    _, rec = F.third_octave_levels(y, FS)
    _, lk = F.third_octave_levels(synthesize(ring, kept, TRUE_BG, FS), FS)
    assert np.max(np.abs(lk - rec)) < 1.5


def test_background_recovered_from_a_synthetic_healthy_record():
    """Shaft lines within 5 % where they stand 20 dB over the broadband floor, within 50 % where they
    stand less (the 4x line here); absent ones read 0; broadband 1/3-octave levels within 1 dB."""
    n = int(8 * FS)
    sig = {'accel_x': np.zeros(n), 'accel_y': np.zeros(n), 'speed': np.full(n, 2 * math.pi * SHAFT_HZ),
           'supply_hz': np.full(n, 2 * SHAFT_HZ)}
    y = synthesize(sig, None, TRUE_BG, FS)
    bg = fit_background(y, FS, SHAFT_HZ, 2 * SHAFT_HZ)
    for k, a in enumerate(TRUE_BG.shaft_lines_m_s2):
        assert bg.shaft_lines_m_s2[k] == pytest.approx(a, rel=0.05 if a > 0.02 else 0.5)
    y2 = synthesize(sig, None, BackgroundParams(band_centres_hz=bg.band_centres_hz,
                                                band_rms_m_s2=bg.band_rms_m_s2), FS)
    y1 = synthesize(sig, None, BackgroundParams(band_centres_hz=TRUE_BG.band_centres_hz,
                                                band_rms_m_s2=TRUE_BG.band_rms_m_s2), FS)
    _, l1 = F.third_octave_levels(y1, FS)
    _, l2 = F.third_octave_levels(y2, FS)
    assert np.max(np.abs(l2 - l1)) < 1.0


def _cfg():
    return load_config(scenario='cwru_6205', overrides=[
        'simulation.sample_rate_hz=12000', 'simulation.bearing_substeps=16',
        'path={direct_gain: 0.5, modes: [{frequency_hz: 3000, damping_ratio: 0.05, gain: 100}], '
        'equalizer: {band_centres_hz: [200, 1000], gains_db: [-10, 4]}}',
        'background={shaft_lines_m_s2: [0.1], band_centres_hz: [1000], band_rms_m_s2: [0.2]}'])


def test_path_and_background_are_chunking_invariant_and_seeded():
    a = Twin(_cfg()).advance(6000)['accel_y']
    tw = Twin(_cfg())
    b = np.concatenate([tw.advance(n)['accel_y'] for n in (1, 999, 2500, 2500)])
    assert np.array_equal(a, b)
    c = Twin(_cfg(), seed=3).advance(6000)['accel_y']
    assert not np.array_equal(a, c)
    plain = load_config(scenario='cwru_6205', overrides=['simulation.sample_rate_hz=12000',
                                                         'simulation.bearing_substeps=16'])
    assert not np.allclose(Twin(plain).advance(6000)['accel_y'], a)


@pytest.mark.parametrize('override, message', [
    ('path={gain: 1}', 'unknown key path.gain'),
    ('path={modes: [{frequency_hz: 7000, damping_ratio: 0.05, gain: 1}]}', 'below half the sample rate'),
    ('path={modes: [{frequency_hz: 3000, damping_ratio: 2, gain: 1}]}', 'damping_ratio'),
    ('background={band_centres_hz: [100], band_rms_m_s2: []}', 'same length'),
    ('path={equalizer: {band_centres_hz: [100, 8000], gains_db: [1, 2]}}', 'band at 8000 Hz'),
    ('path={equalizer: {band_centres_hz: [100], gains_db: [60]}}', 'gains_db'),
    ('path={equalizer: {band_centres_hz: [100], gains_db: [1, 2]}}', 'same length'),
    ('background={band_centres_hz: [100, 10000], band_rms_m_s2: [0.1, 0.1]}', 'band at 10000 Hz'),
])
def test_bad_path_or_background_sections_are_refused(override, message):
    with pytest.raises(UserError, match=message):
        Twin(load_config(scenario='cwru_6205', overrides=['simulation.sample_rate_hz=12000', override]))


@pytest.mark.parametrize('text, location, angle', [
    ('outer_race@6:00', 'outer_race', 270.0), ('outer_race@3:00', 'outer_race', 0.0),
    ('or@12', 'outer_race', 90.0), ('inner_race', 'inner_race', 270.0),
    ('ball@4:30', 'rolling_element', 315.0)])
def test_fault_positions_read_as_clock_times(text, location, angle):
    from bearing_twin.calibration.fit import parse_fault
    assert parse_fault(text) == (location, pytest.approx(angle))


@pytest.mark.parametrize('fault, key', [('outer_race', 'bpfo'), ('inner_race', 'bpfi'),
                                        ('rolling_element', 'bsf')])
def test_effective_contact_angle_recovers_the_angle_of_a_shifted_line(fault, key):
    """A line where a bearing with an 8 deg contact angle puts it gives back 8 deg (within 0.01 deg)."""
    from dataclasses import replace
    from bearing_twin.calibration.fit import effective_contact_angle
    from bearing_twin.model.bearing_geometry import bearing_by_designation, fault_frequencies
    g = bearing_by_designation('6205')
    found = fault_frequencies(replace(g, contact_angle_rad=math.radians(8.0)), 30.0)[key]
    alpha = effective_contact_angle(g, fault, fault_frequencies(g, 30.0)[key], found)
    assert math.degrees(alpha) == pytest.approx(8.0, abs=0.01)
    assert effective_contact_angle(g, fault, 100.0, 100.0) is None


@pytest.mark.slow
@pytest.mark.timeout(600)
@pytest.mark.parametrize('true_scatter', [0.0, 2.0])
def test_depth_scatter_recovered_from_the_twins_own_output(true_scatter):
    """A 'recording' made by the twin (seed 1) with regular or irregular impacts, seen through a path
    with a background, scored as calibrate scores it against twins of every candidate scatter (seed 0,
    so no realisation is matched sample for sample): the regular one is kept regular, the irregular
    one is given its own scatter back (measured: best scores 0.01 and 0.38, the neighbours' 3.2 and 2.6)."""
    from bearing_twin.analysis.detector import DetectorSettings, diagnose
    from bearing_twin.calibration.fit import SCATTERS, SEARCH_S, Record, _Target, most_regular
    fault = lambda s: _fault_entry('outer_race', 'parabolic', 0.3e-3, 270.0, s)   # noqa: E731
    data = twin_data('6205', SHAFT_HZ, FS, fault(true_scatter))
    data['simulation']['seed'] = 1
    y = synthesize(simulate(data, SEARCH_S), TRUE_PATH, TRUE_BG, FS)
    cfg = load_config(data=data)
    d = diagnose(y, FS, SHAFT_HZ, cfg.geometry)
    assert d.verdict == 'outer_race'
    rec = Record('twin', y, FS, SHAFT_HZ, d.verdict, 'faulty', 'outer_race', d)
    target = _Target(rec, cfg.geometry, TRUE_BG, DetectorSettings(), SEARCH_S)
    scores = {s: target.evaluate(simulate(twin_data('6205', SHAFT_HZ, FS, fault(s)), SEARCH_S))[0]
              for s in SCATTERS}
    chosen = most_regular(scores)
    assert chosen == true_scatter, scores


def test_the_search_stretch_aims_at_the_whole_records_kurtosis():
    """The fault search scores 4 s, but a few rare strong impacts later in the record are part of what
    it shows: the kurtosis a candidate has to reach is the whole record's (a moment, which does not grow
    with the length as the crest factor's maximum does)."""
    from bearing_twin.analysis.detector import DetectorSettings, diagnose
    from bearing_twin.analysis.synthetic import impulse_train_signal
    from bearing_twin.calibration.fit import MAX_FIT_S, SEARCH_S, Record, _Target
    from bearing_twin.model.bearing_geometry import bearing_by_designation
    g = bearing_by_designation('6205')
    y = impulse_train_signal(FS, MAX_FIT_S, g, SHAFT_HZ, 'outer_race', amplitude=5.0, seed=3).signal
    late = np.arange(int(6 * FS), y.size, int(0.7 * FS))
    y[late] += 60.0                                     # rare strong events after the first 4 s
    d = diagnose(y, FS, SHAFT_HZ, g)
    rec = Record('synthetic', y, FS, SHAFT_HZ, d.verdict, 'faulty', 'outer_race', d)
    search = _Target(rec, g, TRUE_BG, DetectorSettings(), SEARCH_S)
    whole, first = F.statistics(y)['kurtosis'], F.statistics(y[:int(SEARCH_S * FS)])['kurtosis']
    assert whole > 1.5 * first
    assert search.kurtosis == pytest.approx(whole, rel=1e-12)


def test_a_shape_the_score_does_not_tell_apart_is_named_with_its_size():
    """The first search stage's best of each shape: the other shape is reported where it scores within
    one target tolerance of the best (its size then differs: a prediction across size depends on it),
    and not where it scores worse. (On the twin's own output, a 0.6 mm rectangular outer-race spall
    at 12 kHz, kurtosis 4.1: parabolic 1.38 mm scored 0.28, rectangular 1.38 mm 0.85.)"""
    from bearing_twin.calibration.fit import _shapes_not_told_apart
    results = {('rectangular', 0.002, 1.382e-3): 0.853, ('rectangular', 0.002, 0.267e-3): 3.3,
               ('rectangular', 0.02, 0.267e-3): 13.2, ('parabolic', 0.002, 1.382e-3): 0.278,
               ('parabolic', 0.002, 0.267e-3): 3.5}
    assert _shapes_not_told_apart(results, 'parabolic') == 'rectangular 1.38 mm, score 0.85 against 0.28'
    results[('rectangular', 0.002, 1.382e-3)] = 1.4
    assert _shapes_not_told_apart(results, 'parabolic') == ''


def test_a_size_at_its_bound_gives_way_to_one_inside_that_scores_as_well():
    """IR014_0 (drive end), measured: parabolic 7.146 mm (the top of the grid, 0.9 d) scored 6.44 on the
    whole record, the refined 2.68 mm 6.61; the two are not told apart, so the inside one is taken
    instead of refusing the record. Where the inside one scores worse by more than 1, the bound stays
    (and calibrate refuses it)."""
    from bearing_twin.calibration.fit import _inside_the_bounds
    lo, hi = 0.01e-3, 7.146e-3
    assert _inside_the_bounds({(0.0, hi): 6.435, (0.0, 2.6755e-3): 6.614}, lo, hi) == (0.0, 2.6755e-3)
    assert _inside_the_bounds({(0.0, hi): 6.435, (0.0, 2.6755e-3): 7.5}, lo, hi) == (0.0, hi)
    assert _inside_the_bounds({(2.0, 0.0762e-3): 2.5, (2.0, 0.08e-3): 2.6}, lo, hi) == (2.0, 0.0762e-3)
