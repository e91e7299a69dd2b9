"""Is a record more impulsive than any bearing without impacts can make it?

A healthy rolling bearing in steady running gives a vibration whose amplitude distribution is close
to Gaussian, kurtosis 3; damage that makes impacts raises it (Dyer & Stewart 1978, "Detection of
rolling element bearing damage by statistical vibration analysis", J. Mech. Design 100, 229-235).
Healthy machines also modulate their noise (unbalance at the shaft rate, uneven rolling elements at
the cage rate), which raises the kurtosis without any impact: Gaussian noise n(t) under a sinusoidal
modulation, (1 + m cos wt) n(t), has kurtosis 3 (1 + 3 m^2 + 3 m^4 / 8) / (1 + m^2 / 2)^2, largest
at the full depth m = 1: 35/6. Several tones of the same total depth give less. Above that bound,
and above it by more than the estimate's spread at the probability pfa, the record holds impacts (or
bursts) whatever their source.

The spread of the estimate is measured on the record itself by batch means: the record cut into
BLOCKS equal parts, the spread of their kurtoses over sqrt(BLOCKS), with Student's t of BLOCKS - 1
degrees of freedom (e.g. Law & Kelton, "Simulation Modeling and Analysis", batch means). It holds for
any process whose correlation is short against a block, modulated noise included, whose spread the
Gaussian formula (24 / N times the sum over lags of the correlation's fourth power) understates
several-fold at m = 1.
"""
from dataclasses import dataclass
import math

import numpy as np
from scipy.stats import t as student_t

MODULATED_NOISE_MAX_KURTOSIS = 35.0 / 6.0
BLOCKS = 16


@dataclass(frozen=True)
class Impulsiveness:
    kurtosis: float
    standard_error: float
    threshold: float            # the bound plus the spread at pfa

    @property
    def impulsive(self):
        return self.kurtosis > self.threshold

    def to_dict(self):
        return {'kurtosis': round(self.kurtosis, 3), 'standard_error': round(self.standard_error, 4),
                'threshold': round(self.threshold, 3), 'impulsive': self.impulsive}


def impulsiveness(signal, pfa):
    """The record's kurtosis against the bound of modulated noise, at the one-sided probability pfa."""
    x = np.asarray(signal, float)
    if x.size < 2 * BLOCKS or not float(np.ptp(x)) > 0:
        return Impulsiveness(3.0, 0.0, math.inf)
    k = _kurtosis(x)
    blocks = [_kurtosis(b) for b in np.array_split(x, BLOCKS)]
    se = float(np.std(blocks, ddof=1)) / math.sqrt(BLOCKS)
    return Impulsiveness(k, se, MODULATED_NOISE_MAX_KURTOSIS + float(student_t.isf(pfa, BLOCKS - 1)) * se)


def _kurtosis(x):
    x2 = (x - x.mean()) ** 2
    m2 = float(np.mean(x2))
    return float(np.mean(x2 * x2)) / m2 ** 2 if m2 > 0 else 3.0
