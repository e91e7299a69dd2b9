"""The machine's own vibration, measured on a record: discrete lines at multiples of the shaft speed
and of the supply frequency, and the broadband rest as the levels of the twin's background bands.

A line's amplitude is read from a flat-top-windowed FFT (no scalloping loss between bins) of the whole
record (peak amplitude, m/s^2) at the
highest bin within the search window around k x its frequency, where it stands at least LINE_DB over
the median of its neighbourhood; supply harmonics that fall within three bins of a shaft harmonic are
counted as shaft lines (the two cannot be told apart at that resolution). The broadband part is the
Welch PSD with the lines cut out; the band RMS values are the non-negative least-squares fit of the
powers the twin's band noises (model.transmission) put into each 1/3-octave band to the record's.
"""
import math

import numpy as np
from scipy.ndimage import median_filter
from scipy.optimize import nnls
from scipy.signal.windows import flattop

from bearing_twin.calibration.features import psd
from bearing_twin.model.transmission import BackgroundParams, band_psd_shape

SHAFT_ORDERS = 10
SUPPLY_ORDERS = 6
LINE_DB = 6.0
LINE_SEARCH_FRACTION = 0.005
BAND_LOWEST_HZ = 20.0
BAND_TOP_FRACTION = 0.45
POINTS_PER_BAND = 6


def line_amplitudes(x, fs_hz, f0_hz, orders, exclude_hz=()):
    x = np.asarray(x, float) - np.mean(x)
    n = x.size
    w = flattop(n)
    spec = np.abs(np.fft.rfft(x * w)) * 2.0 / w.sum()
    df = fs_hz / n
    floor = median_filter(spec, size=max(9, int(round(5.0 / df))), mode='nearest')
    out = []
    for k in range(1, orders + 1):
        fk = k * f0_hz
        if fk >= 0.45 * fs_hz or any(abs(fk - e) < 3 * df for e in exclude_hz):
            out.append(0.0)
            continue
        half = max(2, int(math.ceil(LINE_SEARCH_FRACTION * fk / df)))
        i = int(round(fk / df))
        lo, hi = max(1, i - half), min(spec.size, i + half + 1)
        j = lo + int(np.argmax(spec[lo:hi]))
        over = 20 * math.log10(spec[j] / max(floor[j], 1e-30))
        # the broadband floor under the line adds its power
        out.append(float(math.sqrt(spec[j] ** 2 - floor[j] ** 2)) if over >= LINE_DB else 0.0)
    return out


def _lines_removed(f, p, freqs):
    p = p.copy()
    df = f[1] - f[0]
    smooth = median_filter(p, size=max(9, int(round(20.0 / df))), mode='nearest')
    for fl in freqs:
        m = np.abs(f - fl) <= max(3 * df, LINE_SEARCH_FRACTION * fl + 2 * df)
        p[m] = smooth[m]
    return p


def band_centres(fs_hz):
    n1 = math.floor(10 * math.log10(BAND_TOP_FRACTION * fs_hz))
    return [10 ** (n / 10) for n in range(math.ceil(10 * math.log10(BAND_LOWEST_HZ)), n1 + 1)]


def fit_bands(f, p_target, fs_hz, centres=None, p_scale=None, match_total=True):
    """Band RMS (m/s^2) whose band noises give p_target's power in each band: non-negative least
    squares on the powers within the bands' 1/3-octave edges (each band's filter also leaks into its
    neighbours), each error relative to p_scale's power there (by default the target's own)."""
    centres = band_centres(fs_hz) if centres is None else centres
    df = f[1] - f[0]
    masks = [(f >= c * 10 ** -0.05) & (f < min(c * 10 ** 0.05, 0.5 * fs_hz)) for c in centres]
    t = np.array([np.sum(p_target[m]) * df for m in masks])
    w = t if p_scale is None else np.array([np.sum(p_scale[m]) * df for m in masks])
    w = np.maximum(w, 1e-12 * max(float(w.max()), 1e-30))
    shapes = [band_psd_shape(c, f, fs_hz) for c in centres]
    a = np.array([[np.sum(sh[m]) * df for sh in shapes] for m in masks])
    c2, _ = nnls(a / w[:, None], t / w)
    # relative errors favour the weak bands; the total power over the bands is the target's
    model = float(np.sum(a @ c2))
    if match_total and model > 0:
        c2 = c2 * float(np.sum(t)) / model
    return centres, np.sqrt(c2)


def _smooth_log(f, p, fraction=1 / 12):
    """Power average over +-fraction/2 octave around each bin (so that a band sees its mean level)."""
    c = np.concatenate([[0.0], np.cumsum(p)])
    lo = np.searchsorted(f, f * 2 ** (-fraction / 2))
    hi = np.searchsorted(f, f * 2 ** (fraction / 2), side='right')
    hi = np.maximum(hi, lo + 1)
    return (c[hi] - c[lo]) / (hi - lo)


def background_psd(params, f, fs_hz):
    """Broadband PSD of the background bands at f (lines not included)."""
    out = np.zeros_like(np.asarray(f, float))
    for c, rms in zip(params.band_centres_hz, params.band_rms_m_s2):
        out += rms ** 2 * band_psd_shape(c, f, fs_hz)
    return out


def fit_background(x, fs_hz, shaft_hz, supply_hz, broadband=True):
    """BackgroundParams of a record of the machine: lines, and (where broadband) the band levels."""
    shaft_freqs = [k * shaft_hz for k in range(1, SHAFT_ORDERS + 1)]
    shaft = line_amplitudes(x, fs_hz, shaft_hz, SHAFT_ORDERS)
    supply = line_amplitudes(x, fs_hz, supply_hz, SUPPLY_ORDERS, exclude_hz=shaft_freqs)
    if not broadband:
        return BackgroundParams(shaft_lines_m_s2=tuple(shaft), supply_lines_m_s2=tuple(supply))
    f, p = psd(x, fs_hz)
    lines = [k * shaft_hz for k, a in enumerate(shaft, 1) if a > 0] + \
            [k * supply_hz for k, a in enumerate(supply, 1) if a > 0]
    p = _lines_removed(f, p, lines)
    centres, rms = fit_bands(f, p, fs_hz)
    return BackgroundParams(shaft_lines_m_s2=tuple(shaft), supply_lines_m_s2=tuple(supply),
                            band_centres_hz=tuple(float(round(c, 3)) for c in centres),
                            band_rms_m_s2=tuple(float(r) for r in rms))
