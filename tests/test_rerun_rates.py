"""bearing_twin.viz.rates: the anti-alias filter, streaming decimation and the full-rate bursts."""
import numpy as np
import pytest
from scipy.signal import freqz

from bearing_twin.viz.rates import (ATTENUATION_DB, PASS_FRACTION, Decimator, Rates, factor_for, fir_taps,
                                    in_bursts)


@pytest.mark.parametrize('factor', [2, 5, 10, 20])
def test_filter_passes_the_band_and_stops_what_would_alias(factor):
    h = fir_taps(factor)
    assert h.size % 2 == 1 and np.allclose(h, h[::-1])          # linear phase: odd, symmetric
    w, resp = freqz(h, worN=1 << 15, fs=1.0)
    nyq_out = 0.5 / factor
    gain_db = 20 * np.log10(np.abs(resp) + 1e-300)
    assert np.abs(gain_db[w <= PASS_FRACTION * nyq_out]).max() < 0.1
    assert gain_db[w >= nyq_out].max() < -ATTENUATION_DB + 1


def test_chunked_decimation_equals_one_block_and_the_centred_filter():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(20_000, 2))
    t = np.arange(x.shape[0], dtype=np.int64) * 20_000
    one_t, one_y = Decimator(10).add(t, x)
    d = Decimator(10)
    parts = [d.add(t[i:i + 777], x[i:i + 777]) for i in range(0, x.shape[0], 777)]
    np.testing.assert_array_equal(np.concatenate([p[0] for p in parts]), one_t)
    np.testing.assert_allclose(np.concatenate([p[1] for p in parts]), one_y, rtol=0, atol=1e-12)
    h = fir_taps(10)
    idx = one_t // 20_000
    assert np.all(idx % 10 == 0)
    np.testing.assert_allclose(one_y[:, 0], np.convolve(x[:, 0], h, mode='same')[idx], atol=1e-12)


def test_a_tone_in_the_pass_band_comes_through_on_time_and_one_above_does_not():
    fs, n = 50_000.0, 50_000
    t_s = np.arange(n) / fs
    t = np.round(t_s * 1e9).astype(np.int64)
    td, y = Decimator(10).add(t, np.column_stack([np.sin(2 * np.pi * 1000 * t_s),
                                                 np.sin(2 * np.pi * 4000 * t_s)]))
    ref = np.sin(2 * np.pi * 1000 * td * 1e-9)
    assert np.abs(y[:, 0] - ref).max() < 1e-3      # no delay: the filter's delay is taken out
    assert np.abs(y[:, 1]).max() < 2e-3            # 4 kHz would alias to 1 kHz at 5 kHz: stopped


def test_factor_and_bursts():
    assert factor_for(50_000, 5000) == 10 and factor_for(12_000, 5000) == 2 and factor_for(5000, 5000) == 1
    assert factor_for(48_000, None) == 1
    t = np.arange(0, 30_000_000_000, 100_000_000, dtype=np.int64)
    m = in_bursts(t, 0, Rates(period_s=10.0, burst_s=0.5))
    assert m.sum() == 15 and m[:5].all() and not m[5] and m[100]
    assert not in_bursts(t, 0, Rates(burst_s=0.0)).any()
