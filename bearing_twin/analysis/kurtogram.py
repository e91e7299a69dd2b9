"""Fast kurtogram: the frequency band where the signal is most impulsive (Antoni 2007).

J. Antoni, "Fast computation of the kurtogram for the detection of transient faults", MSSP 21 (2007)
108-124. The 1/3-binary tree of bands is kept (levels 0, 1, 1.6, 2, 2.6, ...); each band's complex
envelope is obtained by an ideal filter in the frequency domain and critical decimation (one inverse
FFT per band of the band's own length), which costs a few FFTs of the record per level instead of
Antoni's filter-bank recursion. Spectral kurtosis of a complex envelope c: E|c|^4 / (E|c|^2)^2 - 2.
"""
from dataclasses import dataclass

import numpy as np
import scipy.fft


@dataclass(frozen=True)
class Kurtogram:
    levels: np.ndarray        # level of each row (0, 1, 1.6, 2, 2.6, ...)
    rows: list                # per row: array of (lo_hz, hi_hz, kurtosis)
    band_hz: tuple            # band of the largest kurtosis
    kurtosis: float           # its value


def band_kurtosis(X, fs_hz, n, n_bands, min_bins=8, wanted=None):
    """Spectral kurtosis of n_bands equal bands of [0, fs/2] from the one-sided spectrum X of n samples.

    Returns an array (n_bands, 3) of lo_hz, hi_hz, kurtosis; bands narrower than min_bins FFT bins
    get kurtosis nan (too few envelope samples to estimate it), and so do those that wanted (a function
    of that array's edges giving a mask of the bands wanted) does not want.
    """
    n_pos = X.size
    width = n_pos // n_bands
    out = np.full((n_bands, 3), np.nan)
    df = fs_hz / n
    edges = np.arange(n_bands + 1) * width
    out[:, 0] = edges[:-1] * df
    out[:, 1] = edges[1:] * df
    keep = np.ones(n_bands, bool) if wanted is None else wanted(out)
    if width < min_bins or not keep.any():
        return out
    c = scipy.fft.ifft(X[:n_bands * width].reshape(n_bands, width)[keep], axis=1)
    p = np.abs(c) ** 2
    m2 = p.mean(axis=1)
    m4 = (p * p).mean(axis=1)
    with np.errstate(invalid='ignore', divide='ignore'):
        out[keep, 2] = np.where(m2 > 0, m4 / (m2 * m2) - 2.0, np.nan)
    return out


def fast_kurtogram(x, fs_hz, max_level=6, min_band_hz=0.0, exclude_low_hz=0.0, max_hi_hz=None):
    """Kurtogram of x over the 1/3-binary tree down to max_level.

    Parameters: x (1-D array), fs_hz, max_level (finest level: bands of fs/2 / 2^max_level),
    min_band_hz (bands narrower than this are not candidates: the band must pass the fault's
    modulation sidebands), exclude_low_hz (bands whose lower edge is below this are not candidates:
    the lowest band carries shaft-rate mechanics, not resonance bursts), max_hi_hz (bands reaching
    above this are not candidates: near Nyquist the anti-alias filter's roll-off leaves a whitened
    signal of noise and aliased spikes whose kurtosis means nothing).
    Returns a :class:`Kurtogram`; band_hz is the candidate band of largest kurtosis; rows holding no
    candidate band have kurtosis nan.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    X = scipy.fft.rfft(x - x.mean())[:-1] if n % 2 == 0 else scipy.fft.rfft(x - x.mean())
    top = fs_hz / 2 if max_hi_hz is None else max_hi_hz

    def candidate(r):
        return (r[:, 1] - r[:, 0] >= min_band_hz) & (r[:, 0] >= exclude_low_hz) & (r[:, 1] <= top + 1e-9)

    # Rows without a candidate band are left nan: their kurtosis would decide nothing.
    levels, rows = [], []
    for level in range(max_level + 1):
        levels.append(float(level))
        rows.append(band_kurtosis(X, fs_hz, n, 2 ** level, wanted=candidate))
        if level >= 1 and level + 0.6 <= max_level:
            levels.append(level + 0.6)
            rows.append(band_kurtosis(X, fs_hz, n, 3 * 2 ** (level - 1), wanted=candidate))
    levels = np.asarray(levels)
    best, best_k = (0.0, fs_hz / 2), -np.inf
    for r in rows:
        ok = candidate(r) & np.isfinite(r[:, 2])
        if ok.any():
            i = np.flatnonzero(ok)[np.argmax(r[ok, 2])]
            if r[i, 2] > best_k:
                best, best_k = (float(r[i, 0]), float(r[i, 1])), float(r[i, 2])
    return Kurtogram(levels=levels, rows=rows, band_hz=best, kurtosis=best_k)
