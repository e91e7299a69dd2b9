"""Fitting and checking the verdict confidence: logistic fits, reliability table, calibration error.

The inputs are diagnoses of labelled records (evaluation.Result with the detector's
details['confidence_inputs']); the outputs are the coefficients of confidence.py and the figures that
say how well the confidence matches how often the verdict is right.
"""
import numpy as np
import scipy.optimize

from bearing_twin.analysis.confidence import fault_features, healthy_features

RIDGE = 1e-4   # a weak penalty keeps the fit finite where one feature separates the classes


def design(results):
    """(fault X, fault y, healthy X, healthy y): features and 'the verdict is right' (1/0) of the
    fault-verdict and healthy-verdict records (a fault verdict that came out unclear because a second
    family competes counts by its leading family; one whose family the detector did not confirm is
    never given, and is left out)."""
    fx, fy, hx, hy = [], [], [], []
    for r in results:
        ci = r.details.get('confidence_inputs')
        if not ci or not ci.get('confirmed', True):
            continue
        if ci['kind'] == 'fault':
            fx.append(fault_features(ci['lead_excess'], ci['runner_excess'], ci['consistency']))
            fy.append(float(ci['lead'] == r.label))
        else:
            hx.append(healthy_features(ci['margin'], ci['periods']))   # the twin's lines are all testable
            hy.append(float(r.label == 'healthy'))
    return (np.array(fx).reshape(-1, 4), np.array(fy), np.array(hx).reshape(-1, 3), np.array(hy))


# Signs the physics fixes, so that a small sweep cannot fit the opposite: a fault verdict is more
# likely right the stronger its own evidence, the weaker the runner-up's and the more spectra show it;
# a healthy verdict the
# further below the threshold the strongest family stays and the more impact periods the record holds.
FAULT_SIGNS = ((None, None), (0.0, None), (None, 0.0), (0.0, None))
HEALTHY_SIGNS = ((None, None), (None, 0.0), (0.0, None))


def fit_logistic(X, y, bounds=None):
    """Coefficients minimising the log-loss (plus RIDGE |w|^2 on the slopes), by L-BFGS-B within bounds."""
    if y.size == 0:
        return [0.0] * X.shape[1]

    def loss(w):
        z = X @ w
        # log(1 + e^z) - y z, stable for either sign
        ll = np.logaddexp(0.0, z) - y * z
        p = 1.0 / (1.0 + np.exp(-z))
        grad = X.T @ (p - y) / y.size
        grad[1:] += 2 * RIDGE * w[1:]
        return ll.mean() + RIDGE * float(w[1:] @ w[1:]), grad

    res = scipy.optimize.minimize(loss, np.zeros(X.shape[1]), jac=True, method='L-BFGS-B', bounds=bounds)
    return [round(float(v), 4) for v in res.x]


def reliability(confidences, correct, n_bins=10):
    """Rows (lo, hi, count, mean confidence, fraction right) of equal-width confidence bins, and the
    expected calibration error: sum over bins of count/N x |fraction right - mean confidence|
    (Guo, Pleiss, Sun & Weinberger 2017, "On calibration of modern neural networks")."""
    c = np.asarray(confidences, dtype=float)
    ok = np.asarray(correct, dtype=float)
    rows, ece = [], 0.0
    edges = np.linspace(0.0, 1.0, n_bins + 1)
    for i in range(n_bins):
        m = (c >= edges[i]) & ((c < edges[i + 1]) if i < n_bins - 1 else (c <= 1.0))
        if m.any():
            rows.append((edges[i], edges[i + 1], int(m.sum()), float(c[m].mean()), float(ok[m].mean())))
            ece += m.sum() / c.size * abs(ok[m].mean() - c[m].mean())
    return rows, float(ece)


def format_reliability(rows, ece, title):
    lines = [title, f'{"confidence":>12s} {"records":>8s} {"mean conf":>10s} {"right":>7s}']
    for lo, hi, n, mc, fr in rows:
        lines.append(f'{lo:5.1f}-{hi:<6.1f} {n:8d} {mc:10.3f} {fr:7.3f}')
    lines.append(f'expected calibration error: {ece:.3f}')
    return '\n'.join(lines)
