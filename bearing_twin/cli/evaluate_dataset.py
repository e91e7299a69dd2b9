"""`bearing-twin evaluate-dataset DIR`: the fault analysis on every segment of a generated dataset."""
import json
import sys

HELP = 'run the fault analysis over a dataset: confusion matrix and detection rate by size, speed, noise'
LABELS = ('healthy', 'outer_race', 'inner_race', 'rolling_element')


def add_arguments(p):
    p.add_argument('directory', metavar='DIR', help='dataset folder written by `bearing-twin dataset`')
    p.add_argument('--channel', default='accel_y', help='signal channel to analyse (default accel_y)')
    p.add_argument('--groups', type=int, default=6,
                   help='most groups per parameter; more distinct values are binned (default 6)')
    p.add_argument('--json', action='store_true', help='print the results as one JSON object')


def run(args):
    from tqdm import tqdm
    from bearing_twin.analysis.detector import minimum_duration_s
    from bearing_twin.analysis.evaluation import evaluate
    from bearing_twin.dataset import detectability as D
    from bearing_twin.dataset.segments import geometry_of, read_manifest, segment_signals
    from bearing_twin.errors import UserError
    if not 1 <= args.groups <= 50:
        raise UserError(f'--groups {args.groups}: must be in [1, 50]')
    rows = read_manifest(args.directory)
    usable, mixed, short = [], 0, 0
    for r in rows:
        if r['label'] not in LABELS:
            mixed += 1
        elif r['duration_s'] < minimum_duration_s(r['shaft_hz'], geometry_of(r)):
            short += 1
        else:
            usable.append(r)
    if not usable:
        raise UserError(f'{args.directory}: no segment to evaluate ({len(rows)} segments: {mixed} with '
                        f'mixed fault types, {short} shorter than the analysis needs at their speed)')
    signals = tqdm(segment_signals(args.directory, usable, args.channel), total=len(usable), unit='segment',
                   desc='evaluate', disable=not sys.stderr.isatty())
    records = ((f'{r["run_id"]}#{r["segment_index"]}', sig, r['sample_rate_hz'], r['shaft_hz'],
                geometry_of(r), r['label']) for r, sig in signals)
    ev = evaluate(records)
    items = list(zip(usable, (res.verdict for res in ev.results)))
    tables = {title: D.rate_table(items, col, scale, args.groups) for title, col, scale in D.VARIABLES}
    (ta, ca, sa), (tb, cb, sb) = D.VARIABLES[0], D.VARIABLES[1]
    grid = D.map_2d(items, ca, sa, cb, sb, args.groups)
    counts = ev.counts()
    faults = ev.faults()
    rate = counts['correct_location'] / len(faults) if faults else None
    if args.json:
        print(json.dumps({'segments': len(rows), 'evaluated': len(usable), 'skipped_mixed': mixed,
                          'skipped_short': short, 'counts': counts, 'detection_rate': rate,
                          'confusion': ev.confusion(), 'tables': tables,
                          'map': {'rows': ta, 'columns': tb, **grid},
                          'segments_results': [{'name': res.name, 'label': res.label, 'verdict': res.verdict,
                                                'confidence': res.confidence} for res in ev.results]}))
        return 0
    print(f'{args.directory}: {len(usable)} of {len(rows)} segments evaluated (channel {args.channel}); '
          f'skipped {mixed} with mixed fault types, {short} too short for their speed')
    print()
    print(format_confusion(ev.confusion()))
    print()
    if faults:
        print(f'detection rate (verdict = fault location): {counts["correct_location"]}/{len(faults)} '
              f'= {100 * rate:.1f} %; unclear {counts["unclear"]}, '
              f'called healthy {counts["called_healthy"]}, '
              f'confidently wrong {counts["confidently_wrong"]}')
    if counts['healthy_windows']:
        print(f'healthy segments called faulty: '
              f'{counts["healthy_called_faulty"]}/{counts["healthy_windows"]}')
    for title, table in tables.items():
        if table['groups']:
            print()
            print(D.format_rate_table(title, table))
    if grid['rows']:
        print()
        print(D.format_map(ta, tb, grid))
    return 0


def format_confusion(conf):
    from bearing_twin.analysis.detector import VERDICTS
    lines = ['confusion matrix (rows: label, columns: verdict)',
             f'{"":16s}' + ''.join(f'{v:>16s}' for v in VERDICTS)]
    for label, row in conf.items():
        if sum(row.values()):
            lines.append(f'{label:16s}' + ''.join(f'{row[v]:16d}' for v in VERDICTS))
    return '\n'.join(lines)
