"""Each signal-processing step on a synthetic signal whose answer is known."""
import numpy as np
import pytest
from scipy.stats import kurtosis

from bearing_twin.analysis.envelope import squared_envelope_spectrum
from bearing_twin.analysis.kurtogram import fast_kurtogram
from bearing_twin.analysis.order_tracking import angular_resample
from bearing_twin.analysis.prewhitening import cepstrum_prewhiten, lpc_residual
from bearing_twin.analysis.synthetic import impulse_train_signal
from bearing_twin.model.bearing_geometry import bearing_by_designation, fault_frequencies, fault_lines

FS = 20000.0
G = bearing_by_designation('6205')


def _outer(seed=0, **kw):
    kw.setdefault('amplitude', 8.0)
    return impulse_train_signal(FS, 2.0, G, 25.0, 'outer_race', seed=seed, **kw)


def test_fault_orders_of_6205_match_the_cwru_table():
    o = G.orders()
    # CWRU Bearing Data Center table, multiples of shaft speed (../shared/data/cwru/README.md)
    assert o['bpfo'] == pytest.approx(3.5848, rel=2e-3)
    assert o['bpfi'] == pytest.approx(5.4152, rel=2e-3)
    assert 2 * o['bsf'] == pytest.approx(4.7135, rel=2e-3)
    assert o['ftf'] == pytest.approx(0.39828, rel=2e-3)


def test_fault_lines_give_the_sidebands_each_fault_produces():
    ff = fault_frequencies(G, 30.0)
    assert fault_lines(G, 30.0, 'inner_race')['sideband_spacing'] == pytest.approx(30.0)
    re = fault_lines(G, 30.0, 'rolling_element', 3)
    assert re['sideband_spacing'] == pytest.approx(ff['ftf'])
    assert re['harmonics'] == pytest.approx([2 * ff['bsf'] * k for k in (1, 2, 3)])


def test_cepstrum_prewhitening_removes_discrete_tones_and_keeps_the_impacts():
    s = _outer(tones=((1.0, 40.0), (2.0, 20.0)), tone_hz=((1500.0, 60.0),))
    y = cepstrum_prewhiten(s.signal, FS)
    spec = np.abs(np.fft.rfft(y))
    f = np.fft.rfftfreq(y.size, 1 / FS)
    tone = spec[np.argmin(np.abs(f - 1500.0))]
    assert tone < 3 * np.median(spec)        # the 60 m/s^2 tone is flat with the rest
    assert kurtosis(y) > kurtosis(s.signal) + 1.0   # impulsiveness revealed
    assert np.sqrt(np.mean(y ** 2)) == pytest.approx(1.0)


def test_lpc_residual_removes_a_tone():
    rng = np.random.default_rng(1)
    t = np.arange(40000) / FS
    x = 50 * np.sin(2 * np.pi * 1234.0 * t) + rng.standard_normal(t.size)
    r = lpc_residual(x, FS, order=20)
    assert np.std(r) < 0.1 * np.std(x)


def test_kurtogram_finds_the_resonance_band():
    s = _outer(resonance_hz=3500.0, tone_hz=((8000.0, 30.0),))
    kg = fast_kurtogram(s.signal, FS, max_level=5)
    lo, hi = kg.band_hz
    assert lo <= 3500.0 <= hi and hi - lo <= 2500.0
    assert kg.kurtosis > 1.0


def test_kurtogram_respects_the_band_limits():
    s = _outer(resonance_hz=9500.0)
    kg = fast_kurtogram(s.signal, FS, max_level=5, max_hi_hz=0.9 * FS / 2)
    assert kg.band_hz[1] <= 0.9 * FS / 2 + 1e-6


def test_squared_envelope_spectrum_peaks_at_the_impact_rate():
    s = _outer(noise_rms=2.0)
    f, a = squared_envelope_spectrum(s.signal, FS, (4500.0, 7500.0), max_freq_hz=500.0)
    fpk = f[np.argmax(a[f > 20]) + np.count_nonzero(f <= 20)]
    assert fpk == pytest.approx(s.fault_hz, rel=0.01)


def test_angular_resampling_sharpens_a_line_under_a_speed_ramp():
    def prof(t):
        return 20.0 + 10.0 * t      # 20 -> 40 Hz in 2 s
    s = impulse_train_signal(FS, 2.0, G, None, 'outer_race', amplitude=8.0, speed_profile=prof, seed=3,
                             tones=())
    speed = 2 * np.pi * (20.0 + 10.0 * np.arange(s.signal.size) / FS)
    y, spr, mean_hz = angular_resample(s.signal, FS, speed)
    assert mean_hz == pytest.approx(30.0, rel=1e-3)
    fs_ang = spr * mean_hz
    bpfo = G.orders()['bpfo'] * mean_hz

    def peak_ratio(sig, fs):
        f, a = squared_envelope_spectrum(sig, fs, (4500.0, 7500.0), max_freq_hz=400.0)
        near = np.abs(f - bpfo) < 0.01 * bpfo
        return a[near].max() / np.median(a)

    assert peak_ratio(y, fs_ang) > 5 * peak_ratio(s.signal, FS)


def test_functions_need_the_sampling_rate():
    with pytest.raises(ValueError):
        cepstrum_prewhiten(np.ones(100), 0.0)
