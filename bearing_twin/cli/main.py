"""`bearing-twin` command line: one module per subcommand in bearing_twin.cli.

Each subcommand module defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
Adding a subcommand means adding its module and its name to SUBCOMMANDS; nothing else changes.
"""
import argparse
import importlib
import sys

from bearing_twin.errors import UserError

# name on the command line -> module in bearing_twin.cli
SUBCOMMANDS = {
    'simulate': 'simulate',
    'bench': 'bench',
    'analyze': 'analyze',
    'evaluate': 'evaluate',
    'evaluate-cwru': 'evaluate_cwru',
    'fit-confidence': 'fit_confidence',
    'evaluate-simulated': 'evaluate_simulated',
    'demo': 'demo',
    'up': 'up',
    'bench-realtime': 'bench_realtime',
    'import': 'import_',
    'compare': 'compare',
    'calibrate': 'calibrate',
    'bench-calibrate': 'bench_calibrate',
    'bench-bags': 'bench_bags',
    'view': 'view',
    'bench-rerun': 'bench_rerun',
    'reproduce': 'reproduce',
    'dataset': 'dataset',
    'evaluate-dataset': 'evaluate_dataset',
    'bench-dataset': 'bench_dataset',
}


def _available():
    found = {}
    for name, module in SUBCOMMANDS.items():
        try:
            found[name] = importlib.import_module('bearing_twin.cli.' + module)
        except ModuleNotFoundError as exc:
            if exc.name != 'bearing_twin.cli.' + module:
                raise
    return found


def build_parser():
    parser = argparse.ArgumentParser(
        prog='bearing-twin',
        description='Digital twin of an induction motor with a faulty rolling-element bearing.')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True
    for name, module in _available().items():
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except UserError as exc:
        print(f'bearing-twin {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'bearing-twin {args.command}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
