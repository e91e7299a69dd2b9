"""The transmission path from the bearing to the sensor, fitted to a recording's spectrum.

Model of the recorded PSD: P_rec(f) = |H(f)|^2 P_twin(f) + P_background(f), with P_twin the PSD of the
twin's own ring acceleration at the recording's speed, H the path of model.transmission (a flat part and
structural modes) evaluated exactly as the twin filters, and P_background the machine's own vibration.
The residual is the level difference in dB over 1/6-octave bins (at least twice the twin's line spacing
wide) from 100 Hz to 0.4 fs (power means within a bin, so that a narrow resonance counts by its energy).
Modes are added one at a time where the model falls shortest of the recording, each refit of all
parameters is a bounded scipy.optimize.least_squares in log10 of each parameter, and a mode is kept only
where it lowers the residual by MIN_GAIN_DB (and its gain and frequency stay off their bounds); at the
end all gains are scaled together so that the modelled power over the fitted range equals the record's
(a fit in dB matches the mean level of a lumpy spectrum, which lies below its power, and the RMS is the
figure a user checks first). The uncertainty of each parameter is the standard error from the Jacobian
at the solution (s^2 (J^T J)^-1, s^2 the residual variance), as a factor on the parameter.

Where the recorded kurtosis is given, one more residual asks the path output (a 1 s excerpt, with the
background's variance added as independent Gaussian noise) to have it: the spectrum alone leaves the
modes' damping loosely fixed, and the damping sets how long each impact rings, hence how impulsive
the signal is.
"""
from dataclasses import dataclass, field, replace
import math

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import lfilter

from bearing_twin.errors import UserError
from bearing_twin.model.transmission import Mode, ModeCache, PathParams, mode_filter, path_response

FIT_LOWEST_HZ = 100.0
FIT_TOP_FRACTION = 0.4
BIN_OCTAVES = 1.0 / 6
MAX_MODES = 5
MIN_GAIN_DB = 0.3
DAMPING_BOUNDS = (0.01, 0.3)
GAIN_BOUNDS = (1e-4, 1e6)
DIRECT_BOUNDS = (1e-6, 1e5)
START_DAMPING = 0.05
KURTOSIS_TOLERANCE = 0.2        # a kurtosis 20 % off weighs ...
KURTOSIS_WEIGHT = 0.5           # ... like 1 dB over a quarter of the bins
KURTOSIS_EXCERPT_S = 1.0
UNDETERMINED = 10.0


@dataclass
class PathFit:
    path: PathParams
    residual_db: float                      # RMS of the level difference over the bins
    uncertainty: dict = field(default_factory=dict)   # parameter -> +- factor (1 sigma), e.g. 1.05
    n_bins: int = 0
    bins_hz: np.ndarray = None
    recorded_db: np.ndarray = None
    model_db: np.ndarray = None
    damping_at_bound: tuple = ()            # (frequency_hz, damping_ratio) of modes held at a bound
    modes_residual_db: float = None         # residual_db of the modes alone, where an equaliser followed


class _Problem:
    def __init__(self, f, p_rec, p_twin, p_bg, fs_hz, min_bin_hz=0.0):
        lo, hi = FIT_LOWEST_HZ, FIT_TOP_FRACTION * fs_hz
        sel = (f >= lo) & (f <= hi)
        if sel.sum() < 16:
            raise UserError('the record is too short or too slowly sampled for the path fit '
                            f'(fewer than 16 spectral lines between {lo:g} and {hi:g} Hz)')
        self.f, self.pt, self.pb, self.fs = f[sel], p_twin[sel], p_bg[sel], fs_hz
        edges = [lo]
        while edges[-1] < hi:
            edges.append(edges[-1] + max(edges[-1] * (2 ** BIN_OCTAVES - 1), min_bin_hz))
        b = np.searchsorted(np.array(edges), self.f, side='right')
        _, self.bins = np.unique(b, return_inverse=True)
        self.nb = int(self.bins.max()) + 1
        self.counts = np.bincount(self.bins, minlength=self.nb)
        self.centres = np.exp(np.bincount(self.bins, np.log(self.f), self.nb) / self.counts)
        self.p_rec_fine = p_rec[sel]
        self.target = 10 * np.log10(self.mean(p_rec[sel]) + 1e-30)
        self.twin_bin = self.mean(self.pt)
        self.lo, self.hi = lo, hi
        self.kurt = None
        self.z = np.exp(-2j * math.pi * self.f / fs_hz)
        # each mode's response on the bins and output on the excerpt, by (frequency, damping): the
        # solver's finite differences change one parameter at a time
        self.responses, self.outputs = ModeCache(), ModeCache()

    def mean(self, v):
        return np.bincount(self.bins, v, self.nb) / self.counts

    def kurtosis_residual(self, path):
        """ln(kurtosis of path(twin) + Gaussian background / recorded kurtosis) / ln(1 + tolerance), the
        background's part by the moments of a sum of independent signals."""
        if self.kurt is None:
            return np.zeros(0)
        k = kurtosis_with_background(modes_output(path, self.excerpt, self.fs, self.outputs), self.bg_var)
        return np.array([self.kurt_weight * math.log(k / self.kurt) / math.log(1 + KURTOSIS_TOLERANCE)])

    def residual(self, theta):
        path = _decode(theta)
        return np.concatenate([self.model_db(path) - self.target, self.kurtosis_residual(path)])

    def model_db(self, path):
        h2 = np.abs(path_response(path, self.f, self.fs, self.z, self.responses)) ** 2
        return 10 * np.log10(self.mean(h2 * self.pt + self.pb) + 1e-30)


def modes_output(path, x, fs_hz, outputs=None):
    """x through the path's flat part and modes (not its equaliser); outputs: a ModeCache of each
    mode's unit-gain output for this x, kept by the caller between calls."""
    y = path.direct_gain * x
    for m in path.modes:
        key = (m.frequency_hz, m.damping_ratio)
        out = None if outputs is None else outputs.get(key)
        if out is None:
            out = lfilter(*mode_filter(m, fs_hz), x)
            if outputs is not None:
                outputs[key] = out
        y = y + m.gain * out
    return y


def kurtosis_with_background(y, bg_var):
    """Kurtosis of y plus independent Gaussian noise of variance bg_var (the moments of a sum of
    independent signals)."""
    y = y - y.mean()
    m2, m4 = float(np.mean(y ** 2)), float(np.mean(y ** 4))
    return (m4 + 6 * m2 * bg_var + 3 * bg_var ** 2) / (m2 + bg_var) ** 2


def _decode(theta):
    modes = tuple(Mode(10 ** theta[i], 10 ** theta[i + 1], 10 ** theta[i + 2])
                  for i in range(1, theta.size, 3))
    return PathParams(direct_gain=float(10 ** theta[0]), modes=modes)


def _bounds(n_modes, prob):
    lo = [math.log10(DIRECT_BOUNDS[0])] + [math.log10(prob.lo), math.log10(DAMPING_BOUNDS[0]),
                                           math.log10(GAIN_BOUNDS[0])] * n_modes
    hi = [math.log10(DIRECT_BOUNDS[1])] + [math.log10(prob.hi), math.log10(DAMPING_BOUNDS[1]),
                                           math.log10(GAIN_BOUNDS[1])] * n_modes
    return np.array(lo), np.array(hi)


def _solve(prob, theta0):
    lo, hi = _bounds((theta0.size - 1) // 3, prob)
    theta0 = np.clip(theta0, lo + 1e-9, hi - 1e-9)
    res = least_squares(prob.residual, theta0, bounds=(lo, hi),
                        method='trf', x_scale=1.0, diff_step=1e-4, max_nfev=200)
    return res


def _rms(r):
    return float(np.sqrt(np.mean(r ** 2)))


def fit_path(f, p_rec, p_twin, p_bg, fs_hz, max_modes=MAX_MODES, min_bin_hz=0.0, kurtosis=None) -> PathFit:
    """Fit the path; f and the PSDs on one grid (features.psd). A bin is at least min_bin_hz wide:
    twice the spacing of the twin's own lines, so that at low frequency, where the twin's response is
    a comb of fault harmonics with nothing between them, every bin holds some of its energy."""
    prob = _Problem(f, p_rec, p_twin, p_bg, fs_hz, min_bin_hz)
    if kurtosis is not None:
        twin_signal, kurt_rec, bg_var = kurtosis
        prob.excerpt = np.asarray(twin_signal[:int(KURTOSIS_EXCERPT_S * fs_hz)], float)
        prob.kurt, prob.bg_var = float(kurt_rec), float(bg_var)
        prob.kurt_weight = math.sqrt(prob.nb) * KURTOSIS_WEIGHT
    excess = np.maximum(10 ** (prob.target / 10) - prob.mean(prob.pb), 1e-30)
    ratio = excess / np.maximum(prob.twin_bin, 1e-30)
    theta = np.array([0.5 * math.log10(float(np.median(ratio)))])
    res = _solve(prob, theta)
    best, best_rms = res, _rms(res.fun)
    while (best.x.size - 1) // 3 < max_modes:
        theta = best.x
        model = prob.model_db(_decode(theta))
        deficit = prob.target - model
        taken = [10 ** theta[i] for i in range(1, theta.size, 3)]
        for j in np.argsort(deficit)[::-1]:
            fc = prob.centres[j]
            if deficit[j] < 3.0:
                j = None
                break
            if all(abs(fc / t - 1) > 0.05 for t in taken):
                break
        else:
            j = None
        if j is None:
            break
        need = max(10 ** (prob.target[j] / 10) - 10 ** (model[j] / 10), 1e-30)
        g = math.sqrt(need / max(prob.twin_bin[j], 1e-30))
        trial = _solve(prob, np.concatenate([theta, [math.log10(fc), math.log10(START_DAMPING),
                                                      math.log10(max(g, GAIN_BOUNDS[0] * 10))]]))
        if _rms(trial.fun) > best_rms - MIN_GAIN_DB:
            break
        best, best_rms = trial, _rms(trial.fun)
    best = _drop_pinned(prob, best)
    path = _power_matched(prob, _decode(best.x))
    return PathFit(path=_sorted(path), residual_db=_rms(best.fun[:prob.nb]),
                   uncertainty=_uncertainty(best, path),
                   n_bins=prob.nb, bins_hz=prob.centres, recorded_db=prob.target,
                   model_db=prob.model_db(path), damping_at_bound=_damping_at_bound(best))


def with_path(fit, path, f, p_rec, p_twin, p_bg, fs_hz, min_bin_hz=0.0) -> PathFit:
    """fit with its path replaced (an equaliser added): model and residual on the same bins, the
    modes' own residual kept as modes_residual_db."""
    prob = _Problem(f, p_rec, p_twin, p_bg, fs_hz, min_bin_hz)
    model = prob.model_db(path)
    return replace(fit, path=path, model_db=model, residual_db=_rms(model - prob.target),
                   modes_residual_db=fit.residual_db)


def _power_matched(prob, path):
    """All gains scaled together so that the modelled power over the fitted range is the record's: a
    fit in dB matches the mean level of a lumpy spectrum, which lies below its power."""
    h2 = np.abs(path_response(path, prob.f, prob.fs, prob.z)) ** 2
    p_path = float(np.sum(h2 * prob.pt))
    want = float(np.sum(prob.p_rec_fine - prob.pb))
    if not (p_path > 0 and want > 0):
        return path
    s = math.sqrt(want / p_path)
    return PathParams(direct_gain=path.direct_gain * s,
                      modes=tuple(Mode(m.frequency_hz, m.damping_ratio, m.gain * s) for m in path.modes))


def _pinned_modes(res):
    """Modes whose frequency or gain sits at a bound: a gain at its floor is a mode the record does not
    need, a frequency at the edge of the fitted range fits what lies outside it. A damping at its
    bound keeps the mode: the record's resonance is as sharp (or as broad) as the path allows, and
    still a resonance."""
    hit = np.flatnonzero(res.active_mask != 0)
    return sorted({(i - 1) // 3 for i in hit if i > 0 and (i - 1) % 3 != 1})


def _damping_at_bound(res):
    """(frequency, damping) of the modes whose damping the fit leaves at a bound (within 0.03 %: the
    solver stays inside its bounds, and marks a bound active only where the gradient pushes on it)."""
    lo, hi = math.log10(DAMPING_BOUNDS[0]), math.log10(DAMPING_BOUNDS[1])
    return tuple((float(10 ** res.x[i - 1]), float(10 ** res.x[i])) for i in range(2, res.x.size, 3)
                 if min(res.x[i] - lo, hi - res.x[i]) < 1e-4)


def _drop_pinned(prob, res):
    """A mode held at a bound is not what the record asks for: drop it and refit, until none is; a
    fit that cannot do without one is refused."""
    for _ in range(MAX_MODES + 1):
        pinned = _pinned_modes(res)
        if not pinned:
            return res
        keep = [0] + [i for m in range((res.x.size - 1) // 3) if m not in pinned
                      for i in range(1 + 3 * m, 4 + 3 * m)]
        if len(keep) == res.x.size:
            break
        res = _solve(prob, res.x[keep])
    path = _decode(res.x)
    raise UserError('the transmission path fit keeps a mode at its bounds '
                    f'({", ".join(f"{m.frequency_hz:.0f} Hz" for m in path.modes)}; frequency '
                    f'{prob.lo:g}-{prob.hi:g} Hz, damping {DAMPING_BOUNDS}, gain {GAIN_BOUNDS})')


def _uncertainty(res, path):
    j = res.jac
    m, n = j.shape
    s2 = float(np.sum(res.fun ** 2)) / max(1, m - n)
    try:
        cov = np.linalg.pinv(j.T @ j) * s2
    except np.linalg.LinAlgError:
        return {}
    sig = np.sqrt(np.maximum(np.diag(cov), 0.0))
    out = {'path.direct_gain': float(10 ** min(sig[0], 300.0))}
    for k in range((n - 1) // 3):
        f = 10 ** res.x[1 + 3 * k]
        for name, i in (('frequency_hz', 1), ('damping_ratio', 2), ('gain', 3)):
            out[f'path.mode@{f:.0f}Hz.{name}'] = float(10 ** min(sig[i + 3 * k], 300.0))
    # a factor beyond UNDETERMINED means the record does not pin that parameter down
    return {k: (v if v <= UNDETERMINED else None) for k, v in out.items()}


def _sorted(path):
    return PathParams(direct_gain=path.direct_gain,
                      modes=tuple(sorted(path.modes, key=lambda m: m.frequency_hz)))
