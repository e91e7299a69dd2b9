# Confidence of the analysis verdicts: logistic coefficients
# (bearing_twin.analysis.confidence).
# fault:   P(right) = 1 / (1 + exp(-(a0 + a1 log10(1 + lead_excess)
#                                   + a2 runner_excess / lead_excess + a3 consistency)))
# healthy: P(right) = 1 / (1 + exp(-(b0 + b1 margin + b2 log10 periods)))
# Written by `bearing-twin fit-confidence --seed 0 --write` on 2026-12-18:
# twin sweep bearings=('6203_paper', '6205'), speeds_rpm=(900.0, 1500.0), lengths_mm=(0.1, 0.3, 1.0), noise_factors=(1.0, 8.0, 32.0, 128.0), healthy_runs=9, duration_s=(1.0, 3.0); 576 records;
# expected calibration error 0.030 in sample, 0.024 two-fold cross-validated.
# Kept when another rotating part's comb was set aside (docs/analysis.md, fit-confidence): on that detector
# ECE 0.030 on the same sweep, 0.089 on the held-out part; the refit's weaker runner-up weight was not taken.
# Kept again when lines on the multiples of another family's higher sidebands were set aside: ECE 0.026
# on the sweep, 0.080 held out (the refit there, fault [-3.5574, 5.9827, -5.4008, 4.1059], not taken).
source: twin sweep (576 records, seed 0), bearing-twin fit-confidence
fault: [-1.6654, 4.1192, -3.2289, 0.0]
healthy: [-2.2722, -0.6346, 0.6033]
