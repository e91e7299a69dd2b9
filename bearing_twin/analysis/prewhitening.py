"""Removal of discrete (deterministic) components before envelope analysis.

Gear, shaft and electrical lines are stationary sinusoids; bearing impacts are random-phase
(cyclostationary) bursts. Flattening the spectrum leaves the impulsive part to dominate the envelope.
"""
import numpy as np
import scipy.fft
import scipy.linalg
import scipy.signal


def cepstrum_prewhiten(x, fs_hz):
    """Cepstrum pre-whitening: keep the phase, set every spectral magnitude to one.

    Equivalent to zeroing the real cepstrum at all quefrencies but zero (Randall & Antoni 2011,
    "Rolling element bearing diagnostics - a tutorial", MSSP 25, Sec. 3.3; Sawalhi & Randall 2011).

    Parameters: x (1-D array), fs_hz (sampling rate; unused by the operation, taken so that every
    function of this package has the same signature). Returns the whitened signal, same length, unit RMS.
    """
    _check_fs(fs_hz)
    x = np.asarray(x, dtype=float)
    X = scipy.fft.rfft(x - x.mean())
    mag = np.abs(X)
    # Bins of zero magnitude (DC after mean removal) have no phase to keep.
    floor = 1e-12 * (mag.max() if mag.size and mag.max() > 0 else 1.0)
    y = scipy.fft.irfft(np.where(mag > floor, X / np.maximum(mag, floor), 0.0), n=x.size)
    rms = np.sqrt(np.mean(y * y))
    return y / rms if rms > 0 else y


def lpc_residual(x, fs_hz, order=None):
    """Linear-prediction (AR) residual: what an AR model fitted to the whole signal cannot predict.

    The AR model captures the stationary spectrum (discrete lines and resonances); the bursts of a
    spall are left in the residual (Sawalhi, Randall & Endo 2007). Default order: 1 ms of samples,
    capped at 100. Returns the residual, same length.
    """
    _check_fs(fs_hz)
    x = np.asarray(x, dtype=float) - np.mean(x)
    if order is None:
        order = int(min(100, max(8, round(1e-3 * fs_hz))))
    if x.size <= 4 * order:
        raise ValueError(f'signal of {x.size} samples too short for an AR model of order {order}')
    # Autocorrelation at lags 0..order: zero padding by order keeps them free of wrap-around.
    nfft = scipy.fft.next_fast_len(x.size + order + 1, real=True)
    spec = scipy.fft.rfft(x, nfft)
    r = scipy.fft.irfft(spec.real ** 2 + spec.imag ** 2, nfft)[:order + 1] / x.size
    a = scipy.linalg.solve_toeplitz(r[:order], r[1:order + 1])
    return scipy.signal.lfilter(np.concatenate(([1.0], -a)), [1.0], x)


def _check_fs(fs_hz):
    if not np.isfinite(fs_hz) or fs_hz <= 0:
        raise ValueError(f'sampling rate {fs_hz!r} Hz must be a positive number')
