"""Options shared by the subcommands: a twin from a scenario, the detector's decision settings."""
import sys

from tqdm import tqdm

from bearing_twin.errors import UserError
from bearing_twin.model.config import load_config


def add_config_arguments(parser):
    src = parser.add_mutually_exclusive_group()
    src.add_argument('--scenario', default=None, help='built-in scenario name (default: default)')
    src.add_argument('--config', default=None, help='scenario YAML file')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a configuration entry, e.g. operating.speed_setpoint_rpm=600')
    parser.add_argument('--seed', type=int, default=None, help='random seed (default: from the config)')


def config_from_args(args):
    overrides = list(args.set)
    if args.seed is not None:
        overrides.append(f'simulation.seed={args.seed}')
    return load_config(scenario=args.scenario, path=args.config, overrides=overrides)


def progress(total, desc):
    """A progress bar on a terminal, nothing otherwise."""
    return tqdm(total=total, desc=desc, unit='s', disable=not sys.stderr.isatty(),
                bar_format='{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]')


def positive_duration(text):
    try:
        v = float(text)
    except ValueError:
        raise UserError(f'--duration {text!r}: expected seconds') from None
    if not 0 < v <= 36000:
        raise UserError(f'--duration {text!r}: must be in (0, 36000] s')
    return v


def process_counts(text, option, most):
    """'1,2' -> [1, 2]: the worker counts a benchmark times, each in [1, most]."""
    try:
        counts = [int(w) for w in text.split(',')]
    except ValueError:
        raise UserError(f'{option} {text!r}: expected counts such as 1,2') from None
    if not counts or any(not 1 <= w <= most for w in counts):
        raise UserError(f'{option} {text!r}: each count must be in [1, {most}]')
    return counts


def add_detector_arguments(parser):
    parser.add_argument('--pfa', type=float, default=None,
                        help='false-alarm probability per record of the fault flags (default 1e-3)')
    parser.add_argument('--supply-hz', type=float, action='append', default=None, metavar='HZ',
                        help="the motor's supply frequency, whose electrical lines are set aside (default: "
                             'either mains standard, 50 and 60 Hz; a drive\'s output frequency; repeatable)')


def detector_settings_from_args(args, **extra):
    """DetectorSettings with --pfa and --supply-hz where given (their validation names the option)."""
    from dataclasses import replace
    from bearing_twin.analysis.detector import DetectorSettings
    values = dict(extra)
    if args.pfa is not None:
        values['pfa'] = args.pfa
    if args.supply_hz:
        values['supply_hz'] = tuple(args.supply_hz)
    try:
        return replace(DetectorSettings(), **values)
    except UserError as exc:
        named = str(exc).replace('detector.pfa', '--pfa').replace('detector.supply_hz', '--supply-hz')
        raise UserError(named) from None
