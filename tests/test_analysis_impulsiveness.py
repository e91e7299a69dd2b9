"""Impacts that no fault family locates: the kurtosis against what noise without impacts can reach."""
import numpy as np
from scipy.signal import butter, sosfilt

from bearing_twin.analysis.detector import diagnose
from bearing_twin.analysis.impulsiveness import MODULATED_NOISE_MAX_KURTOSIS, impulsiveness
from bearing_twin.model.bearing_geometry import bearing_by_designation
from tests.test_analysis_false_alarms import binomial_bound

FS, SHAFT = 12000.0, 1750.0 / 60.0
G = bearing_by_designation('6205')
RESONANCE = butter(4, [2500.0, 3500.0], btype='bandpass', fs=FS, output='sos')


def modulated_noise(depth, seed, duration_s=2.0):
    """Resonance-filtered Gaussian noise under a sinusoidal modulation at the shaft rate."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration_s * FS)) / FS
    x = sosfilt(RESONANCE, rng.standard_normal(t.size))
    return x * (1 + depth * np.cos(2 * np.pi * SHAFT * t + rng.uniform(0, 6)))


def theory(depth):
    return 3 * (1 + 3 * depth ** 2 + 3 * depth ** 4 / 8) / (1 + depth ** 2 / 2) ** 2


def test_the_bound_is_the_kurtosis_of_fully_modulated_noise():
    depths = np.linspace(0.0, 1.0, 11)
    assert np.all(np.diff(theory(depths)) > 0)
    assert theory(1.0) == MODULATED_NOISE_MAX_KURTOSIS
    for depth in (0.0, 0.5, 1.0):
        r = impulsiveness(modulated_noise(depth, 7, duration_s=20.0), 1e-3)
        assert abs(r.kurtosis - theory(depth)) < 4 * r.standard_error, (depth, r)


def test_the_batch_means_spread_is_the_spread_of_the_estimate():
    """Over 60 records each, the kurtoses scatter as the standard error each record states (the
    Gaussian formula 24 / N would state a quarter of it for the fully modulated noise)."""
    for depth in (0.0, 1.0):
        rs = [impulsiveness(modulated_noise(depth, 100 + s), 1e-3) for s in range(60)]
        ratio = np.std([r.kurtosis for r in rs]) / np.mean([r.standard_error for r in rs])
        assert 0.7 < ratio < 1.4, (depth, ratio)


def test_noise_without_impacts_is_not_impulsive_even_fully_modulated():
    for depth in (0.0, 1.0):
        flagged = sum(impulsiveness(modulated_noise(depth, 300 + s, 1.0), 1e-3).impulsive for s in range(60))
        assert flagged <= binomial_bound(60, 1e-3), depth


def bursts(seed, per_second=60.0, duration_s=2.0):
    """A resonance rung at random (Poisson) instants on white noise: impacts with no period."""
    rng = np.random.default_rng(seed)
    n = int(duration_s * FS)
    kicks = np.zeros(n)
    at = rng.integers(0, n, rng.poisson(per_second * duration_s))
    kicks[at] = rng.uniform(20.0, 40.0, at.size)
    return sosfilt(RESONANCE, kicks) + rng.standard_normal(n)


def test_impacts_without_a_period_are_unclear_not_healthy():
    """Random bursts are impacts of some source, but no bearing's: no family is significant, and the
    verdict says that something is there rather than that the bearing is healthy."""
    for seed in range(5):
        x = bursts(seed)
        assert impulsiveness(x, 1e-3).impulsive
        d = diagnose(x, FS, SHAFT, G)
        assert d.verdict == 'unclear', (seed, d.scores)
        assert not any(ind['significant'] for ind in d.indicators.values())
        assert any(e.startswith('impulsive') for e in d.details['evidence'])
        assert d.details['impulsiveness']['impulsive']


def test_a_record_too_short_to_split_is_never_called_impulsive():
    assert not impulsiveness(np.r_[np.zeros(10), 5.0, np.zeros(10)], 1e-3).impulsive
    assert not impulsiveness(np.ones(1000), 1e-3).impulsive
