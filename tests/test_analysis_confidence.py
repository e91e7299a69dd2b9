"""The verdict confidence: its fit, its calibration figures, and what it says on known records."""
import math

import numpy as np
import pytest

from bearing_twin.analysis.confidence import (fault_confidence, fault_features, healthy_confidence,
                                              load_model, logistic)
from bearing_twin.analysis.confidence_fit import FAULT_SIGNS, fit_logistic, reliability


def test_the_logistic_fit_recovers_known_coefficients():
    rng = np.random.default_rng(0)
    n = 20000
    X = np.column_stack([np.ones(n), rng.uniform(0, 3, n), rng.uniform(0, 1, n), rng.uniform(0, 1, n)])
    w = np.array([-0.5, 1.5, -2.0, 1.0])
    y = (rng.uniform(size=n) < 1 / (1 + np.exp(-X @ w))).astype(float)
    assert fit_logistic(X, y, FAULT_SIGNS) == pytest.approx(w, abs=0.15)


def test_the_fit_keeps_the_signs_physics_fixes():
    # data that would pull the runner-up's coefficient positive: the bound holds it at 0
    X = np.column_stack([np.ones(200), np.linspace(0, 2, 200), np.linspace(0, 1, 200), np.zeros(200)])
    y = (X[:, 2] > 0.5).astype(float)
    w = fit_logistic(X, y, FAULT_SIGNS)
    assert w[2] <= 0.0


def test_expected_calibration_error_of_known_cases():
    # perfectly calibrated by construction: confidence 0.8, right 8 of 10; 0.3, right 3 of 10
    conf = [0.8] * 10 + [0.3] * 10
    right = [1] * 8 + [0] * 2 + [1] * 3 + [0] * 7
    rows, ece = reliability(conf, right)
    assert ece == pytest.approx(0.0, abs=1e-12) and [r[2] for r in rows] == [10, 10]
    # over-confident: 0.9 claimed, right half the time -> ECE 0.4
    assert reliability([0.9] * 10, [1, 0] * 5)[1] == pytest.approx(0.4)


def test_the_stored_model_says_what_it_was_fitted_on():
    m = load_model()
    assert 'twin sweep' in m['source']
    assert len(m['fault']) == 4 and len(m['healthy']) == 3


def test_confidence_grows_with_the_evidence_and_falls_with_a_rival():
    weak, strong = fault_confidence(1.0, 0.0, 1.0), fault_confidence(100.0, 0.0, 1.0)
    assert 0.0 < weak <= strong < 1.0
    assert fault_confidence(100.0, 90.0, 1.0) < strong
    # a healthy verdict is never certain: a small fault may sit below what the record can show
    assert healthy_confidence(-3.5, 100.0) < 1.0
    assert logistic([0.0, 0.0, 0.0, 0.0], fault_features(5.0, 0.0, 1.0)) == 0.5


@pytest.mark.slow
@pytest.mark.timeout(900)   # 144 twin runs: about 1 min here
def test_the_stored_confidence_is_calibrated_on_a_held_out_part_of_the_twin_sweep():
    """Twin runs the fit never saw (other seeds), drawn like the fitting sweep (bearing-twin
    fit-confidence: spall sizes, noise levels, speeds, half of them healthy), one bearing and one record
    length of it: the expected calibration error of the verdicts is at most 0.1. Measured: 0.080, 30 of
    72 faults located, no wrong place (0.089, 25 and 5, the 6205's balls at 1500 rpm called outer race
    on 2 x BSF - 3 FTF at 0.55-0.86, before lines on the multiples of a rolling element's higher
    sidebands were set aside)."""
    from bearing_twin.analysis.evaluation import evaluate
    from bearing_twin.analysis.simulated import simulated_records
    from bearing_twin.cli.fit_confidence import SWEEP
    ev = evaluate(simulated_records(**{**SWEEP, 'bearings': ('6205',)}, duration_s=1.0, seed=7000))
    assert len(ev.results) == 2 * 4 * 18
    rows, ece = ev.calibration()
    assert sum(r[2] for r in rows) >= 120
    assert ece <= 0.1, rows
    assert ev.counts()['confidently_wrong'] <= 1


def test_a_family_that_cannot_be_tested_lowers_a_healthy_verdict_by_bayes_rule():
    """With the sweep's priors (healthy 1/2, each family 1/6), a fitted confidence of 0.8 and one family
    none of whose lines can be tested: 0.5 / (0.5 + 0.125 x 2/3 + 1/6) = 0.667."""
    m = {'healthy': [math.log(4.0), 0.0, 0.0], 'fault': [0.0] * 4}   # logistic(log 4) = 0.8
    assert healthy_confidence(-5.0, 100.0, 0, m) == pytest.approx(0.8, abs=1e-4)
    expected = 0.5 / (0.5 + 0.125 * 2 / 3 + 1 / 6)
    assert healthy_confidence(-5.0, 100.0, 1, m) == pytest.approx(expected, abs=1e-4)
    # nothing testable: the prior
    assert healthy_confidence(-5.0, 100.0, 3, m) == pytest.approx(0.5, abs=1e-4)
