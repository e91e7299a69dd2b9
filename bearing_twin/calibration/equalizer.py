"""The path's equaliser, fitted after its modes: the smooth remainder of the recorded spectrum at
1/3-octave resolution (model.transmission, ``path.equalizer``).

The modes carry the resonances, whose damping sets how long each impact rings; what they leave is
the rest of the machine's frequency response between the bearing and the sensor (a band-pass mode
cannot lower the fault's harmonic lines at low frequency without lowering what lies between them).
Each band's gain is set so that the twin's part through the path plus the background has the record's
level in that band: bounded scipy.optimize.least_squares on the band levels in dB (each peaking filter
also reaches its neighbours, so the gains are fitted together), the gains held within +-FIT_LIMIT_DB
and pulled weakly towards 0 dB and towards their neighbours' (the remainder of a frame's response is
smooth at this resolution), so that a band the twin's part cannot fill, where no line of the twin's
falls, does not trade against its neighbours. Where the recorded kurtosis is given, one more residual
keeps it, as in the modes' fit: lowering the fault's steady low-frequency lines to the record's band
levels leaves the rest of the twin's signal more impulsive than the record.
"""
from dataclasses import replace
import math

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import sosfilt

from bearing_twin.calibration.features import BAND_TOP_FRACTION, band_levels_from_psd, third_octave_centres
from bearing_twin.calibration.path import KURTOSIS_TOLERANCE, KURTOSIS_WEIGHT, kurtosis_with_background
from bearing_twin.model.transmission import (PathParams, biquad_response, equalizer_sos, path_response,
                                             peaking_filter)

FIT_LIMIT_DB = 20.0      # a factor 10 in amplitude: beyond it the modes, not the remainder, are amiss
# dB of residual per dB of gain: a gain of 20 dB weighs like 1 dB off in one band, a step of 10 dB
# between neighbouring bands like 1 dB off
SIZE_WEIGHT = 0.05
SMOOTHNESS_WEIGHT = 0.1
STEP_DB = 1e-3           # for each filter's slope in its gain


def fit_equalizer(f, p_rec, p_twin, path, p_bg, fs_hz, kurtosis=None) -> PathParams:
    """path with an equaliser such that |H|^2 p_twin + p_bg has the record's 1/3-octave band levels
    (f and the PSDs on one grid; the bands of features.third_octave_centres from 100 Hz to 0.4 fs).
    kurtosis: (the twin's signal through the path's modes, the recorded kurtosis, the background's
    variance): one more residual, weighted as in the modes' fit, keeps the record's kurtosis (lowering
    the fault's steady low-frequency lines makes the rest more impulsive)."""
    centres = third_octave_centres(BAND_TOP_FRACTION * fs_hz)
    if centres.size == 0:
        return path
    base = replace(path, equalizer_centres_hz=(), equalizer_gains_db=())
    sel = (f >= centres[0] * 10 ** -0.05) & (f < centres[-1] * 10 ** 0.05)
    f = f[sel]
    p_model = np.abs(path_response(base, f, fs_hz)) ** 2 * p_twin[sel]
    rec = band_levels_from_psd(f, p_rec[sel], centres)
    p_bg = p_bg[sel]
    df = f[1] - f[0]
    # band membership as band_levels_from_psd counts it, so that the Jacobian is analytic
    member = np.array([(f >= c * 10 ** -0.05) & (f < c * 10 ** 0.05) for c in centres], dtype=float)
    z = np.exp(-2j * math.pi * f / fs_hz)
    z2 = z * z

    def log_gains(gains):
        """ln |E_j(f)|^2 of each band's filter, and its derivative with respect to the band's gain."""
        out, slope = np.empty((centres.size, f.size)), np.empty((centres.size, f.size))
        for j, (c, g) in enumerate(zip(centres, gains)):
            lo, hi = (_log_power(c, g + d, fs_hz, z, z2) for d in (-STEP_DB, STEP_DB))
            out[j] = 0.5 * (lo + hi)
            slope[j] = (hi - lo) / (2 * STEP_DB)
        return out, slope

    def parts(gains):
        logs, slope = log_gains(gains)
        shaped = np.exp(logs.sum(axis=0)) * p_model
        band = member @ (shaped + p_bg) * df
        return shaped, slope, band

    weight = math.sqrt(centres.size) * KURTOSIS_WEIGHT / math.log(1 + KURTOSIS_TOLERANCE)

    def kurtosis_term(gains):
        if kurtosis is None:
            return np.empty(0)
        y, k_rec, bg_var = kurtosis
        eq = replace(base, equalizer_centres_hz=tuple(centres), equalizer_gains_db=tuple(gains))
        sos = equalizer_sos(eq, fs_hz)
        return np.array([weight * math.log(kurtosis_with_background(sosfilt(sos, y), bg_var) / k_rec)])

    def residual(gains):
        _, _, band = parts(gains)
        return np.concatenate([10 * np.log10(np.maximum(band, 1e-30)) - rec, SIZE_WEIGHT * gains,
                               SMOOTHNESS_WEIGHT * np.diff(gains), kurtosis_term(gains)])

    def jacobian(gains):
        shaped, slope, band = parts(gains)
        data = (10 / math.log(10)) * (member * shaped) @ slope.T * df / np.maximum(band, 1e-30)[:, None]
        n = centres.size
        rows = [data, SIZE_WEIGHT * np.eye(n), SMOOTHNESS_WEIGHT * np.diff(np.eye(n), axis=0)]
        if kurtosis is not None:
            k0 = kurtosis_term(gains)[0]
            rows.append(np.array([[(kurtosis_term(gains + STEP_DB * e)[0] - k0) / STEP_DB
                                   for e in np.eye(n)]]))
        return np.vstack(rows)

    res = least_squares(residual, np.zeros(centres.size), jac=jacobian,
                        bounds=(-FIT_LIMIT_DB, FIT_LIMIT_DB), method='trf')
    c = tuple(float(round(v, 3)) for v in centres)
    return replace(base, equalizer_centres_hz=c,
                   equalizer_gains_db=tuple(float(round(g, 3)) for g in res.x))


def _log_power(centre_hz, gain_db, fs_hz, z, z2):
    return np.log(np.abs(biquad_response(*peaking_filter(centre_hz, gain_db, fs_hz), z, z2)) ** 2)


def equalizer_at_limit(path) -> list:
    """Centres (Hz) of the bands whose gain the fit held at its limit."""
    return [c for c, g in zip(path.equalizer_centres_hz, path.equalizer_gains_db)
            if abs(g) >= FIT_LIMIT_DB - 1e-3]

