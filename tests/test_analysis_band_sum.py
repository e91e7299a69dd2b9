"""Band-limited envelope spectra from one FFT, the band-sum evidence and the one-sided slip window."""
import numpy as np
import pytest

from bearing_twin.analysis.detector import DetectorSettings, band_sum_bands, diagnose
from bearing_twin.analysis.envelope import band_squared_envelope_spectra, squared_envelope_spectrum
from bearing_twin.analysis.indicators import slip_window
from bearing_twin.analysis.synthetic import impulse_train_signal
from bearing_twin.model.bearing_geometry import bearing_by_designation

G = bearing_by_designation('6205')


@pytest.mark.parametrize('fs, duration_s', [(12000.0, 2.0), (50000.0, 1.0), (48000.0, 1.0001)])
def test_decimated_band_spectra_equal_the_full_length_spectrum(fs, duration_s):
    s = impulse_train_signal(fs, duration_s, G, 25.0, 'outer_race', resonance_hz=3000.0, amplitude=8.0)
    bands = [(2010.5, 4020.5), (1003.0, 1597.0)]
    f2, spectra = band_squared_envelope_spectra(s.signal, fs, bands, 750.0)
    for band, b in zip(bands, spectra):
        f, a = squared_envelope_spectrum(s.signal, fs, band, 750.0)
        assert np.allclose(f, f2)
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12 * a.max())


def test_band_sum_bands_stay_within_the_limits_and_pass_the_modulation():
    s = DetectorSettings()
    for fs in (12000.0, 48000.0, 50000.0):
        bands = band_sum_bands(fs, 650.0, s)
        assert bands[0][0] == s.band_sum_lowest_hz
        assert all(hi <= s.kurtogram_top_fraction * fs / 2 and hi - lo >= 650.0 for lo, hi in bands)
        assert all(b[0] == a[1] for a, b in zip(bands, bands[1:]))
    assert len(band_sum_bands(12000.0, 650.0, s)) < len(band_sum_bands(48000.0, 650.0, s))
    assert band_sum_bands(2000.0, 650.0, s) == []   # no room above 1 kHz: the candidate is skipped


def test_slip_moves_bpfo_and_ball_lines_down_and_bpfi_up():
    s = DetectorSettings()
    assert slip_window('outer_race', s) == (s.slip_fraction, s.speed_tolerance_fraction)
    assert slip_window('rolling_element', s) == (s.slip_fraction, s.speed_tolerance_fraction)
    assert slip_window('inner_race', s) == (s.speed_tolerance_fraction, s.slip_fraction)


@pytest.mark.parametrize('ratio, located', [(0.985, True), (1.015, False)])
def test_outer_race_found_only_on_the_slip_side(ratio, located):
    # Impacts 1.5 % slower than kinematic (cage slip) are an outer-race fault; 1.5 % faster is not
    # what slip does, so the same lines must not be read as BPFO.
    fs, shaft = 20000.0, 25.0
    sig = impulse_train_signal(fs, 2.0, G, shaft * ratio, 'outer_race', amplitude=8.0, tones=(), seed=3)
    d = diagnose(sig.signal, fs, shaft, G)
    assert (d.verdict == 'outer_race') is located
    if located:
        assert d.indicators['outer_race']['found_hz'] == pytest.approx(sig.fault_hz, rel=0.003)


def test_band_sum_combines_disjoint_bands_by_fishers_method():
    from bearing_twin.analysis.significance import log_fisher
    fs = 48000.0
    sig = impulse_train_signal(fs, 1.0, G, 29.95, 'inner_race', amplitude=8.0, resonance_hz=3500.0, seed=1)
    d = diagnose(sig.signal, fs, 29.95, G)
    bs = d.details['band_sum']
    assert len(bs['bands_hz']) == len(bs['decades']) >= 5
    assert all(b[0] == a[1] for a, b in zip(bs['bands_hz'], bs['bands_hz'][1:]))   # disjoint, adjacent
    for t in ('outer_race', 'inner_race', 'rolling_element'):
        per_band = [-v * np.log(10.0) for v in (b[t] for b in bs['decades'])]
        assert -log_fisher(per_band) / np.log(10.0) == pytest.approx(bs['combined_decades'][t], abs=0.1)
    assert d.verdict == 'inner_race'
