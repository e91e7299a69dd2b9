"""The measured quantities by which a recording and the twin are set side by side (compare) and by
which the twin is fitted to a recording (calibrate). numpy/scipy only.

- statistics: RMS, kurtosis (Pearson, 3 for a Gaussian), crest factor, of the signal less its mean;
- third_octave_levels: band levels (dB re 1 m/s^2 RMS) in the base-ten 1/3-octave bands (IEC 61260
  centres 10^(n/10) Hz, edges at centre x 10^(+-1/20)) whose centres lie from 100 Hz to 0.4 fs;
- fault_line_heights: for each fault family, the height of its envelope-spectrum fundamental over the
  local floor (dB), as the analysis found it (the analysis' own squared-envelope spectrum and band);
- spectrum_similarity: cosine similarity of two envelope spectra on a common grid (1 = same shape),
  each smoothed to a stated resolution first (envelope_similarity: the detector's own).
"""
import math

import numpy as np
from scipy.signal import welch

BAND_LOWEST_HZ = 100.0
BAND_TOP_FRACTION = 0.4     # of the sample rate: the anti-alias filters leave the rest
WITHIN_DB = 3.0


def statistics(x) -> dict:
    x = np.asarray(x, dtype=float)
    xc = x - x.mean()
    rms = float(np.sqrt(np.mean(xc ** 2)))
    kurt = float(np.mean(xc ** 4) / rms ** 4) if rms > 0 else float('nan')
    crest = float(np.max(np.abs(xc)) / rms) if rms > 0 else float('nan')
    return {'rms_m_s2': rms, 'kurtosis': kurt, 'crest_factor': crest}


def spectrum_similarity(f1, a1, f2, a2, resolution_hz=None) -> float:
    """Cosine similarity of two amplitude spectra on a common grid from 1 Hz, after the power of each is
    averaged over resolution_hz (Daniell's smoothed periodogram; None: bin by bin).

    A periodogram does not converge as the record grows: each bin of a noise floor keeps the scatter of
    a Rayleigh amplitude, so two records of one process agree bin by bin only to E[a]^2 / E[a^2] = pi/4
    on their floors, and a speed 0.05 % apart moves their 30th lines by bins. Averaging over M bins
    leaves a relative scatter of 1 / sqrt(M) and takes each line in whole."""
    top = min(f1[-1], f2[-1])
    df = max(f1[1] - f1[0], f2[1] - f2[0])
    grid = np.arange(1.0, top, df)
    if grid.size < 8:
        return float('nan')
    u, v = np.interp(grid, f1, a1), np.interp(grid, f2, a2)
    m = 1 if resolution_hz is None else max(1, int(round(resolution_hz / df)))
    if m > 1:
        kernel = np.ones(m) / m
        u, v = (np.sqrt(np.convolve(w * w, kernel, mode='same')) for w in (u, v))
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    return float(u @ v / (nu * nv)) if nu > 0 and nv > 0 else float('nan')


def envelope_similarity(diag_rec, diag_twin, resolution_bins) -> float:
    """spectrum_similarity of two diagnoses' envelope spectra at the resolution the detector needs of a
    record: min(FTF, shaft frequency) over resolution_bins (DetectorSettings), at which the families'
    lines and their cage and shaft sidebands stay apart."""
    ff = diag_rec.fault_frequencies_hz
    return spectrum_similarity(*diag_rec.spectrum, *diag_twin.spectrum,
                               resolution_hz=min(ff['ftf'], ff['shaft']) / resolution_bins)


def psd(x, fs_hz, resolution_hz=2.0):
    """One-sided Welch PSD ((m/s^2)^2/Hz), Hann, 50 % overlap, at about resolution_hz."""
    x = np.asarray(x, dtype=float)
    nper = int(2 ** math.ceil(math.log2(fs_hz / resolution_hz)))
    nper = min(nper, x.size)
    return welch(x - x.mean(), fs_hz, nperseg=nper)


def third_octave_centres(top_hz, lowest_hz=BAND_LOWEST_HZ):
    n0, n1 = math.ceil(10 * math.log10(lowest_hz) - 1e-9), math.floor(10 * math.log10(top_hz) + 1e-9)
    return np.array([10 ** (n / 10) for n in range(n0, n1 + 1)])


def band_levels_from_psd(f, p, centres):
    """dB re 1 m/s^2 of the RMS in each band (PSD integrated over the band's edges)."""
    df = f[1] - f[0]
    out = []
    for c in centres:
        m = (f >= c * 10 ** -0.05) & (f < c * 10 ** 0.05)
        out.append(10 * math.log10(max(float(np.sum(p[m]) * df), 1e-30)))
    return np.array(out)


def third_octave_levels(x, fs_hz, top_hz=None):
    """(centres Hz, levels dB) from 100 Hz to top_hz (default 0.4 fs)."""
    centres = third_octave_centres(BAND_TOP_FRACTION * fs_hz if top_hz is None else top_hz)
    # the narrowest band (at 100 Hz, 23 Hz wide) spans several PSD bins
    f, p = psd(x, fs_hz, resolution_hz=min(5.0, centres[0] * 0.23 / 4))
    return centres, band_levels_from_psd(f, p, centres)


def band_comparison(x_rec, fs_rec, x_twin, fs_twin) -> dict:
    """Both signals' 1/3-octave levels over the bands both cover, and the fraction within +-3 dB."""
    top = BAND_TOP_FRACTION * min(fs_rec, fs_twin)
    c, lr = third_octave_levels(x_rec, fs_rec, top)
    _, lt = third_octave_levels(x_twin, fs_twin, top)
    diff = lt - lr
    return {'band_centres_hz': [round(float(v), 1) for v in c], 'band_levels_recorded_db': lr.tolist(),
            'band_levels_twin_db': lt.tolist(), 'band_level_difference_db': diff.tolist(),
            'band_levels_within_3db_fraction': float(np.mean(np.abs(diff) <= WITHIN_DB)) if c.size else
            float('nan')}


def fault_line_heights(diagnosis) -> dict:
    """family -> dB of its envelope-spectrum fundamental over the local floor (the analysis' figure)."""
    out = {}
    for fam, ev in diagnosis.indicators.items():
        db = ev.get('harmonics_db_over_floor') if isinstance(ev, dict) else None
        if db:
            out[fam] = float(db[0])
    return out


def rms_db(a, b):
    """20 log10(a / b)."""
    return 20 * math.log10(a / b) if a > 0 and b > 0 else float('nan')


def comparison_figures(x_rec, fs_rec, diag_rec, x_twin, fs_twin, diag_twin, resolution_bins) -> dict:
    """Recorded against twin: the figures compare reports and calibrate fits to (resolution_bins: the
    detector's, DetectorSettings.resolution_bins)."""
    sr, st = statistics(x_rec), statistics(x_twin)
    hr, ht = fault_line_heights(diag_rec), fault_line_heights(diag_twin)
    bands = band_comparison(x_rec, fs_rec, x_twin, fs_twin)
    return {
        'rms_recorded_m_s2': sr['rms_m_s2'], 'rms_twin_m_s2': st['rms_m_s2'],
        'rms_db_difference': rms_db(st['rms_m_s2'], sr['rms_m_s2']),
        'kurtosis_recorded': sr['kurtosis'], 'kurtosis_twin': st['kurtosis'],
        'crest_factor_recorded': sr['crest_factor'], 'crest_factor_twin': st['crest_factor'],
        'band_levels_within_3db_fraction': bands['band_levels_within_3db_fraction'],
        'fault_line_db_recorded': hr, 'fault_line_db_twin': ht,
        'fault_line_db_difference': {k: ht[k] - hr[k] for k in hr if k in ht},
        'envelope_spectrum_similarity': envelope_similarity(diag_rec, diag_twin, resolution_bins),
        'verdict_recorded': diag_rec.verdict, 'verdict_twin': diag_twin.verdict,
        'verdicts_agree': diag_rec.verdict == diag_twin.verdict,
        'bands': bands,
    }
