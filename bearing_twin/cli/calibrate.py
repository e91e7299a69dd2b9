"""`bearing-twin calibrate RECORDING [RECORDING ...] --bearing NAME | --geometry n,d,D,alpha --out FILE.yaml`.
"""
import sys

HELP = 'fit the twin to recordings of a machine (path, background, fault size) and write its configuration'


def add_arguments(p):
    p.add_argument('recordings', nargs='+', metavar='RECORDING',
                   help='one healthy and/or one faulty record of the machine (.mat, .csv, .wav, .npz, .mcap)')
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument('--bearing', help='bearing designation (msg_config/params/bearings.yaml)')
    which.add_argument('--geometry', metavar='n,d,D,alpha',
                       help='another bearing: elements, element and pitch diameter (mm), contact angle '
                            '(deg); its contact stiffness and clearance are the 6205\'s')
    p.add_argument('--channel', default=None, help='channel, as for analyze')
    p.add_argument('--rpm', type=float, default=None, help='shaft speed (rpm) where the files have none')
    p.add_argument('--fs', type=float, default=None, help='sampling rate (Hz) where the files have none')
    p.add_argument('--fault', default=None, metavar='TYPE[@CLOCK]',
                   help='fault of the faulty record, e.g. outer_race@6:00 (default: the analysis verdict; '
                        'outer race at the centre of the load zone, 6:00)')
    p.add_argument('--out', required=True, help='configuration file to write (.yaml)')
    p.add_argument('--jobs', type=int, default=None, metavar='N',
                   help='processes evaluating fault candidates side by side (default: the cores available; '
                        'the result does not depend on it)')
    p.add_argument('--report', default=None, metavar='DIR', help='directory for report.md, calibration.json '
                   'and the fitted spectrum')


def run(args) -> int:
    from pathlib import Path
    from bearing_twin.calibration.config_out import header, write_config, write_report
    from bearing_twin.calibration.fit import calibrate
    from bearing_twin.errors import UserError
    if Path(args.out).suffix.lower() not in ('.yaml', '.yml'):
        raise UserError(f'--out {args.out}: the configuration file name must end in .yaml')
    if args.jobs is not None and args.jobs < 1:
        raise UserError(f'--jobs {args.jobs}: must be at least 1')
    from tqdm import tqdm
    bar = tqdm(desc='calibrate', unit='step', disable=not sys.stderr.isatty(), leave=False)

    def tick(n=1, what=''):
        bar.update(n)
        bar.set_postfix_str(what, refresh=False)

    try:
        cal = calibrate(args.recordings, args.bearing or args.geometry, channel=args.channel, fs=args.fs,
                        rpm=args.rpm, fault=args.fault, progress=tick, jobs=args.jobs)
    finally:
        bar.close()
    out = write_config(cal, args.out)
    print(header(cal).replace('# ', '', 1).replace('\n# ', '\n').rstrip())
    print(f'written: {out} ({cal.seconds:.0f} s)')
    if args.report:
        print('report: ' + write_report(cal, args.report)[0])
    return 0
