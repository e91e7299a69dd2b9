"""`bearing-twin fit-confidence`: fit the verdict confidence on a labelled sweep of the twin's records."""
import datetime
import json

HELP = ('fit the confidence of the analysis verdicts on a labelled sweep of the twin (fault types, sizes, '
        'speeds, noise, healthy) and print its reliability; --write stores it in msg_config/params')

# The sweep spans easy to impossible (0.1 mm spalls under 128 x the sensor noise) at two record lengths,
# with as many healthy runs as faulty ones (a prior of one half: the confidence of a healthy verdict is
# the fraction of such verdicts that are right when faulty and healthy bearings are equally likely).
SWEEP = dict(bearings=('6203_paper', '6205'), speeds_rpm=(900.0, 1500.0), lengths_mm=(0.1, 0.3, 1.0),
             noise_factors=(1.0, 8.0, 32.0, 128.0), healthy_runs=9)
DURATIONS_S = (1.0, 3.0)


def add_arguments(p):
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--write', action='store_true',
                   help='write the coefficients to msg_config/params/confidence.yaml')
    p.add_argument('--json', action='store_true')


def run(args):
    import numpy as np
    from bearing_twin.analysis.confidence import logistic
    from bearing_twin.analysis.confidence_fit import (FAULT_SIGNS, HEALTHY_SIGNS, design, fit_logistic,
                                                     format_reliability, reliability)
    from bearing_twin.analysis.evaluation import evaluate
    from bearing_twin.analysis.simulated import simulated_records
    from bearing_twin.resources import config_dir

    ev = evaluate(rec for i, duration in enumerate(DURATIONS_S)
                  for rec in simulated_records(seed=args.seed + 1000 * i, duration_s=duration, **SWEEP))
    fx, fy, hx, hy = design(ev.results)
    model = {'fault': fit_logistic(fx, fy, FAULT_SIGNS), 'healthy': fit_logistic(hx, hy, HEALTHY_SIGNS)}
    # Two-fold cross-validation: each half's confidences from the fit on the other half.
    conf, right = [], []
    for X, y, signs in ((fx, fy, FAULT_SIGNS), (hx, hy, HEALTHY_SIGNS)):
        idx = np.arange(y.size)
        for k in (0, 1):
            train, test = idx % 2 != k, idx % 2 == k
            w = fit_logistic(X[train], y[train], signs)
            conf += [logistic(w, x) for x in X[test]]
            right += list(y[test])
    rows_cv, ece_cv = reliability(conf, right)
    conf_in = [logistic(model['fault'], x) for x in fx] + [logistic(model['healthy'], x) for x in hx]
    rows_in, ece_in = reliability(conf_in, list(fy) + list(hy))
    c = ev.counts()
    if args.json:
        print(json.dumps({'model': model, 'records': len(ev.results), 'counts': c,
                          'ece_in_sample': ece_in, 'ece_cross_validated': ece_cv}))
    else:
        unconfirmed = sum(not (r.details.get('confidence_inputs') or {}).get('confirmed', True)
                          for r in ev.results)
        print(f'twin sweep: {len(ev.results)} records ({c["healthy_windows"]} healthy), '
              f'{fy.size} with a significant family, {hy.size} with none, {unconfirmed} unclear for want '
              'of a confirmation (left out)')
        print(f'fault model {model["fault"]}, healthy model {model["healthy"]}')
        print(format_reliability(rows_in, ece_in, 'reliability, in sample'))
        print(format_reliability(rows_cv, ece_cv, 'reliability, two-fold cross-validated'))
    if args.write:
        sweep = ', '.join(f'{k}={v}' for k, v in {**SWEEP, 'duration_s': DURATIONS_S}.items())
        path = config_dir() / 'params' / 'confidence.yaml'
        path.write_text(
            '# Confidence of the analysis verdicts: logistic coefficients\n'
            '# (bearing_twin.analysis.confidence).\n'
            '# fault:   P(right) = 1 / (1 + exp(-(a0 + a1 log10(1 + lead_excess)\n'
            '#                                   + a2 runner_excess / lead_excess + a3 consistency)))\n'
            '# healthy: P(right) = 1 / (1 + exp(-(b0 + b1 margin + b2 log10 periods)))\n'
            f'# Written by `bearing-twin fit-confidence --seed {args.seed} --write` '
            f'on {datetime.date.today()}:\n'
            f'# twin sweep {sweep}; {len(ev.results)} records;\n'
            f'# expected calibration error {ece_in:.3f} in sample, {ece_cv:.3f} two-fold cross-validated.\n'
            f'source: twin sweep ({len(ev.results)} records, seed {args.seed}), bearing-twin fit-confidence\n'
            f'fault: {model["fault"]}\nhealthy: {model["healthy"]}\n', encoding='utf-8')
        print(f'wrote {path}')
    return 0
