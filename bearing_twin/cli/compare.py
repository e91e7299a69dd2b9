"""`bearing-twin compare RECORDED.mcap --twin SCENARIO|CONFIG [--out DIR]`."""
import json
from pathlib import Path

HELP = 'compare a recorded bag with the twin driven at the recorded speed (and load)'


def add_arguments(p):
    p.add_argument('recorded', help='bag with bearing/vibration and motor/speed (.mcap)')
    p.add_argument('--twin', required=True, help='scenario name (msg_config/scenarios) or a YAML config file')
    p.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='override a config value (repeatable), e.g. faults.0.length_mm=0.5')
    p.add_argument('--out', help='directory for report.md, compare.json and the PNG plots')
    p.add_argument('--max-duration-s', type=float, default=10.0, help='longest stretch compared (default 10)')
    p.add_argument('--json', action='store_true', help='print the result as JSON')


def run(args) -> int:
    from bearing_twin.bags.comparison import compare
    from bearing_twin.errors import UserError
    from bearing_twin.model.config import load_config
    if not args.max_duration_s > 0:
        raise UserError('--max-duration-s must be positive')
    src = Path(args.twin)
    if src.suffix.lower() in ('.yaml', '.yml') or src.is_file():
        cfg = load_config(path=str(src), overrides=args.set)
    else:
        cfg = load_config(scenario=args.twin, overrides=args.set)
    res = compare(args.recorded, cfg, out_dir=args.out, max_duration_s=args.max_duration_s)
    if args.json:
        print(json.dumps(res, indent=2, default=float))
        return 0
    r, t = res['recorded'], res['twin']
    print(f'recorded: {r["verdict"]:<15} lines {_lines(r)}  RMS {r["rms_m_s2"]:.3g} m/s^2  '
          f'kurtosis {r["kurtosis"]:.3g}  crest {r["crest_factor"]:.3g}')
    print(f'twin:     {t["verdict"]:<15} lines {_lines(t)}  RMS {t["rms_m_s2"]:.3g} m/s^2  '
          f'kurtosis {t["kurtosis"]:.3g}  crest {t["crest_factor"]:.3g}  ({t["drive"]["speed"]})')
    diff = res['line_frequency_difference_percent']
    print('line agreement: ' + (', '.join(f'{k} {v:.2f} %' for k, v in diff.items()) or 'no common line')
          + f'; envelope-spectrum similarity {res["envelope_spectrum_similarity"]:.3f}')
    lines = ', '.join(f'{k} {v:+.1f} dB' for k, v in res['fault_line_db_difference'].items())
    print(f'RMS {res["rms_db_difference"]:+.2f} dB; 1/3-octave bands within 3 dB '
          f'{res["band_levels_within_3db_fraction"] * 100:.0f} %; line heights (twin - recorded) {lines}; '
          f'verdicts ' + ('agree' if res['verdicts_agree'] else 'differ'))
    if 'files' in res:
        print('report: ' + res['files'][0])
    return 0


def _lines(side):
    return ', '.join(f'{k}@{v:.1f}Hz' for k, v in side['lines_hz'].items()) or 'none'
