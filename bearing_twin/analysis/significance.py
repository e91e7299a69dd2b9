"""How unlikely a line in a squared-envelope spectrum is where the signal has no cyclostationarity there.

The squared envelope of a stationary (pre-whitened) Gaussian signal has a continuous spectrum: at a
cyclic frequency alpha with no periodic modulation, the SES value is the sum of many weakly dependent
terms, a circular complex Gaussian variable, so its power |SES(alpha)|^2 is exponential about the local
mean level (Borghesani, Pennacchi, Ricci & Chatterton 2013, "Testing second order cyclostationarity in
the squared envelope spectrum of non-white vibration signals", MSSP 40, Sec. 3; the same holds after
any pre-whitening, which only flattens the level). The local mean level is estimated from the median
power of the neighbouring bins (robust against the lines themselves): for M exponential samples the
median / ln 2 estimates the mean with the variance of the mean of K = M ln^2 2 samples, so the
ratio r = power / (median / ln 2) is distributed about as F(2, 2K): P(r > x) = (1 + x / K)^-K, which
tends to exp(-x) for a wide floor (the CFAR detector of radar, Richards 2005 Ch. 16).

A peak searched over n bins, a family of lines and a set of spectra are combined by the textbook rules:
Sidak for the maximum of n bins, Fisher's method for independent lines of one family (-2 sum ln p is
chi-square with 2k degrees of freedom), Bonferroni for the spectra and families looked at (valid
whatever their dependence).
"""
import math

import numpy as np
import scipy.special

LN2 = math.log(2.0)


def median_floor_equivalent_bins(n_floor_bins):
    """K: the number of exponential samples whose mean is as precise as the median of n_floor_bins."""
    return max(1.0, n_floor_bins * LN2 * LN2)


def log_exceedance(ratio, k_floor):
    """ln P(r > ratio) for a bin of pure noise whose power is divided by a floor estimate worth k_floor
    exponential samples (the F(2, 2K) tail)."""
    if ratio <= 0:
        return 0.0
    return float(-k_floor * math.log1p(ratio / k_floor))


def log_max_of_bins(log_p_one, n_bins):
    """Sidak in logs: ln P(the largest of n_bins independent bins exceeds) from one bin's ln p."""
    if n_bins <= 1:
        return float(log_p_one)
    if log_p_one < -20.0:   # 1 - (1 - p)^n = n p to 1e-8
        return float(min(0.0, log_p_one + math.log(n_bins)))
    p = math.exp(log_p_one)
    return float(math.log(-math.expm1(n_bins * math.log1p(-min(p, 1.0 - 1e-16)))))


def log_fisher(log_p_values):
    """ln of Fisher's combined p-value of independent p-values given as ln p; 0.0 for none."""
    lp = np.minimum(np.asarray(list(log_p_values), dtype=float), 0.0)
    if lp.size == 0:
        return 0.0
    k, y = lp.size, -float(lp.sum())      # -2 sum ln p ~ chi2(2k): P = regularised Gamma(k) tail at y
    q = float(scipy.special.gammaincc(k, y))
    if q > 1e-300:
        return math.log(q)
    # Far in the tail: ln Q(k, y) = (k - 1) ln y - y - ln Gamma(k) + ln(1 + (k - 1) / y + ...)
    return (k - 1) * math.log(y) - y - math.lgamma(k) + math.log1p((k - 1) / y)


def log_bonferroni(log_p, n_tests):
    return float(min(0.0, log_p + math.log(max(1, n_tests))))


def strength(log_p):
    """-log10 p from ln p: the evidence in decades (0 for p = 1)."""
    return float(-log_p / math.log(10.0))
