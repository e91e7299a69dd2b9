"""Band-limited complex envelope and the squared-envelope spectrum (SES).

The SES is the spectrum of |analytic band signal|^2; its lines sit at the impact repetition rates
(BPFO, BPFI, 2 x BSF) and their modulations (Randall & Antoni 2011, Sec. 2.2 and 3.4).
"""
import numpy as np
import scipy.fft


def band_analytic(x, fs_hz, band_hz=None):
    """Analytic signal of x restricted to band_hz=(lo, hi) by an ideal FFT filter (whole band if None)."""
    x = np.asarray(x, dtype=float)
    n = x.size
    # The positive half only: the one-sided spectrum of a real record is all the analytic signal needs.
    # (the Nyquist bin of an even n, the negative frequency of fftfreq, is not passed)
    X = scipy.fft.rfft(x - x.mean())[:(n + 1) // 2]
    f = np.arange(X.size) * (fs_hz / n)
    lo, hi = (0.0, fs_hz / 2) if band_hz is None else band_hz
    keep = (f >= lo) & (f <= hi) & (f > 0)
    Z = np.zeros(n, dtype=complex)
    Z[:X.size][keep] = 2.0 * X[keep]
    return scipy.fft.ifft(Z)


def squared_envelope_spectrum(x, fs_hz, band_hz=None, max_freq_hz=None):
    """Squared-envelope spectrum of x in band_hz.

    Returns (freq_hz, amplitude): one-sided amplitude spectrum of the squared envelope with its mean
    removed, on the record's own resolution fs/N, up to max_freq_hz (fs/2 if None).
    """
    if band_hz is not None and max_freq_hz is not None and band_hz[1] < fs_hz / 2:
        # The same spectrum from a band shifted to baseband and decimated: a fraction of the FFTs.
        freq, (spec,) = band_squared_envelope_spectra(x, fs_hz, [band_hz], max_freq_hz)
        return freq, spec
    z = band_analytic(x, fs_hz, band_hz)
    e = np.abs(z) ** 2
    e -= e.mean()
    n = e.size
    spec = np.abs(scipy.fft.rfft(e)) * (2.0 / n)
    freq = scipy.fft.rfftfreq(n, 1.0 / fs_hz)
    if max_freq_hz is not None:
        m = freq <= max_freq_hz
        freq, spec = freq[m], spec[m]
    return freq, spec


def band_squared_envelope_spectra(x, fs_hz, bands_hz, max_freq_hz):
    """Squared-envelope spectra of x in several bands from one FFT of the record.

    Each band's analytic signal is shifted to baseband and decimated to the fewest samples that keep
    its squared envelope free of aliasing below max_freq_hz, so a band costs an FFT of about
    (band width + max_freq_hz) x T points instead of the record's N; the spectrum is that of
    squared_envelope_spectrum to rounding.

    Parameters: x (1-D), fs_hz, bands_hz (iterable of (lo, hi) in Hz), max_freq_hz.
    Returns (freq_hz, [amplitude per band]) on the record's resolution fs/N up to max_freq_hz.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    X = scipy.fft.rfft(x - x.mean())
    df = fs_hz / n
    n_out = int(np.floor(max_freq_hz / df)) + 1
    out = []
    for lo, hi in bands_hz:
        i0 = max(1, int(np.ceil(lo / df - 1e-9)))
        i1 = int(np.floor(min(hi, fs_hz / 2) / df + 1e-9)) + 1
        seg = X[i0:min(i1, X.size)]
        # |z|^2 spans +-len(seg) bins; a circular length above len(seg) + n_out keeps [0, max_f] clean.
        m = scipy.fft.next_fast_len(max(seg.size + n_out + 1, 2 * n_out))
        # Scaled to the analytic signal of band_analytic (2 X / N per bin), so amplitudes match too.
        z = scipy.fft.ifft(np.concatenate((seg, np.zeros(m - seg.size, complex)))) * (2.0 * m / n)
        e = np.abs(z) ** 2
        spec = np.abs(scipy.fft.rfft(e - e.mean()))[:n_out] * (2.0 / m)
        out.append(spec)
    return np.arange(n_out) * df, out
