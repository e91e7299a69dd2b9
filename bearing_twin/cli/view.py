"""`bearing-twin view FILE.mcap`: a bag (the twin's or an imported recording) as a rerun recording."""
import json
import subprocess
import sys
from pathlib import Path

from bearing_twin.errors import UserError

HELP = 'turn a bag into a rerun recording (.rrd, or a spawned viewer): signals, envelope spectrum, verdicts'


def add_arguments(p):
    p.add_argument('bag', metavar='FILE.mcap', help='a bag from simulate, import or the recorder')
    p.add_argument('--rrd', metavar='OUT.rrd', default=None,
                   help='write the recording here (default without --spawn: FILE.rrd beside the bag)')
    p.add_argument('--spawn', action='store_true', help='open a rerun viewer (needs a desktop)')
    p.add_argument('--bearing', default=None, help='bearing designation for the fault-frequency markers and '
                   'the analysis (default: the bag\'s verdicts\', else 6203_paper, 6205 for an import)')
    p.add_argument('--namespace', default=None, help='the twin\'s namespace where the bag holds several')
    p.add_argument('--channel', default=None, help='vibration field to analyse (default accel_y, or the '
                   'only acceleration field)')
    p.add_argument('--rpm', type=float, default=None, help='shaft speed (rpm) for the analysis where the bag '
                   'has no motor/speed')
    p.add_argument('--recover', action='store_true', help='read the valid chunks of a damaged or truncated '
                   'bag (what was dropped is noted)')
    p.add_argument('--json', action='store_true', help='print the summary as one JSON object')


def run(args):
    from bearing_twin.viz.bag_view import record_bag
    from bearing_twin.viz.sinks import has_display

    bag = Path(args.bag)
    if bag.suffix.lower() != '.mcap':
        raise UserError(f'{bag}: expected an .mcap bag')
    rrd = Path(args.rrd) if args.rrd else (None if args.spawn else bag.with_suffix('.rrd'))
    if args.spawn and not has_display():
        raise UserError('--spawn needs a desktop (no DISPLAY or WAYLAND_DISPLAY here); '
                        'leave it out to write an .rrd file')
    summary = record_bag(bag, rrd, spawn=args.spawn and rrd is None, bearing=args.bearing,
                         namespace=args.namespace, channel=args.channel, rpm=args.rpm,
                         recover=args.recover)
    if args.spawn and rrd is not None:
        # the file is complete: a detached viewer opens it, this command does not wait for it
        subprocess.Popen([str(Path(sys.executable).parent / 'rerun'), str(rrd)], start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if args.json:
        print(json.dumps(summary))
        return 0
    rows = summary['rows']
    print(f'{bag}: {summary["duration_s"]:.2f} s, {rows.get("twin/accel", 0)} vibration samples at the full '
          'rate '
          f'and {rows.get("twin/accel_decimated", 0)} decimated, '
          f'{summary["spectra"]} envelope spectra, {summary["verdicts"]} verdicts '
          f'(from {summary["verdicts_from"]}), bearing {summary["bearing"]}; {summary["seconds"]:.2f} s')
    for note in summary['notes']:
        print(f'note: {note}')
    if rrd is not None:
        print(f'wrote {rrd}; open it with: rerun {rrd}')
    return 0
