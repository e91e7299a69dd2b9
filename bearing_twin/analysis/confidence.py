"""The probability that a verdict is right, from the strength of its evidence.

Two logistic models (Platt scaling: Platt 1999, "Probabilistic outputs for support vector machines"),
fitted by `bearing-twin fit-confidence` on a labelled sweep of the twin's own records and stored with
that sweep's description in msg_config/params/confidence.yaml:
- a fault verdict: from how far the leading family's evidence (-log10 p of its own lines, corrected
  for the spectra) stands above the threshold, the runner-up's as a fraction of it, and in how many
  of the spectra the leader is significant;
- a healthy verdict: from how far below the threshold the strongest family stays, and how many impact
  periods the record holds (a short record cannot show a small fault, so its healthy verdict is less
  sure).
"""
import math

import numpy as np

from bearing_twin.resources import config_dir, load_yaml

_CLIP = 30.0   # decades below the threshold: beyond this a healthy record is as healthy as can be


def load_model():
    """The fitted coefficients: {'fault': [a0, a1, a2, a3], 'healthy': [b0, b1, b2], 'source': ...}."""
    return load_yaml(config_dir() / 'params' / 'confidence.yaml')


_MODEL = None


def _model():
    global _MODEL
    if _MODEL is None:
        _MODEL = load_model()
    return _MODEL


def fault_features(lead_excess, runner_excess, consistency):
    """Features of a fault verdict: log10 of the leader's evidence above the threshold (decades); the
    runner-up's as a fraction of it (0 where it is not significant); and the fraction of the spectra
    (whole band, kurtogram band, band sum) in which the leader is significant on its own. The
    fraction of the runner-up does not grow with the record's length or signal-to-noise ratio, as
    both decades do: in a strong fault's spectrum the other families' windows catch lines too
    (modulation products, the spread of each line by slip), in proportion to the fault's own. An
    impact train rings every resonance it reaches, so a fault seen in one narrow band only is less
    sure than one seen in the whole band and across bands."""
    lead = max(lead_excess, 1e-3)
    return np.array([1.0, math.log10(1.0 + lead), min(max(runner_excess, 0.0) / lead, 1.0), consistency])


def healthy_features(margin, periods):
    """Features of a healthy verdict: the strongest family's distance below the threshold (decades,
    <= 0) and log10 of the impact periods in the record."""
    return np.array([1.0, max(min(margin, 0.0), -_CLIP), math.log10(max(periods, 1.0))])


def logistic(coef, features):
    z = float(np.dot(coef, features))
    return 1.0 / (1.0 + math.exp(-z)) if z > -700 else 0.0


def fault_confidence(lead_excess, runner_excess, consistency, model=None):
    m = model or _model()
    return round(logistic(m['fault'], fault_features(lead_excess, runner_excess, consistency)), 4)


def healthy_confidence(margin, periods, untestable=0, model=None):
    """untestable: fault families none of whose lines could be tested in this record (all on shaft
    harmonics or other families' lines: a 6203's 2 x BSF sits on 4 x shaft). Such a fault would never
    be seen, so Bayes' rule adds its whole prior to the misses: with the sweep's priors (healthy 1/2,
    each family 1/6) and the fitted confidence c = 0.5 / (0.5 + misses), the misses of the testable
    families are (1 - untestable / 3) of 0.5 (1/c - 1) and each untestable family adds 1/6."""
    m = model or _model()
    c = logistic(m['healthy'], healthy_features(margin, periods))
    if untestable and c > 0:
        misses = 0.5 * (1.0 / c - 1.0) * (1.0 - untestable / 3.0) + untestable / 6.0
        c = 0.5 / (0.5 + misses)
    return round(c, 4)
