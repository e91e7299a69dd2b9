"""`bearing-twin analyze INPUT`: envelope-spectrum diagnosis of one recording."""
import json

from bearing_twin.cli.common import add_detector_arguments, detector_settings_from_args
from bearing_twin.errors import UserError

HELP = 'diagnose a vibration recording (.mat, .csv, .wav, .npz, .mcap): verdict, confidence, evidence'


def add_arguments(p):
    p.add_argument('input', metavar='INPUT', help='recording: CWRU .mat, CSV, WAV, .npz from simulate, .mcap')
    g = p.add_mutually_exclusive_group()
    g.add_argument('--bearing', default=None, help='bearing designation from msg_config/params/bearings.yaml '
                   '(default: the bearing a twin recording names, else 6205, the CWRU drive-end bearing)')
    g.add_argument('--geometry', default=None, metavar='n,d,D,alpha',
                   help='bearing geometry: elements, element and pitch diameter (mm), contact angle (deg)')
    p.add_argument('--rpm', type=float, default=None, help='shaft speed (rpm) where the file has none')
    p.add_argument('--fs', type=float, default=None, help='sampling rate (Hz) where the file has none')
    p.add_argument('--channel', default=None, help='channel: DE/FE/BA or a variable name (.mat), column '
                   '(.csv), index (.wav), array name (.npz)')
    p.add_argument('--machine-group', default=None,
                   help='ISO 20816-3 group of msg_config/params/iso20816.yaml (default group2_rigid)')
    p.add_argument('--recover', action='store_true', help='.mcap: analyse the valid chunks of a damaged or '
                   'truncated bag (what was dropped is reported)')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    add_detector_arguments(p)


def _geometry(args, rec):
    """The bearing to diagnose: --geometry, --bearing, the one a twin recording names, else 6205."""
    from bearing_twin.model.bearing_geometry import BearingGeometry, bearing_by_designation, parse_geometry
    if args.geometry:
        return parse_geometry(args.geometry)
    if args.bearing:
        return bearing_by_designation(args.bearing)
    if isinstance(rec.source.get('bearing'), dict):
        # a twin's bag or .npz says which bearing it simulated
        fields = {k: v for k, v in rec.source['bearing'].items() if k in BearingGeometry.__dataclass_fields__}
        return BearingGeometry(**fields)
    return bearing_by_designation('6205')


def run(args):
    from bearing_twin.io.recordings import load_signal
    from bearing_twin.analysis.screening import diagnose_screened, unclear_result

    rec = load_signal(args.input, channel=args.channel, fs=args.fs, rpm=args.rpm, recover=args.recover)
    geometry = _geometry(args, rec)
    if rec.shaft_hz is None and rec.speed_rad_s is None:
        raise UserError(f'{args.input}: the file has no shaft speed; give --rpm')
    settings = detector_settings_from_args(
        args, **({'machine_group': args.machine_group} if args.machine_group else {}))
    try:
        d, plaus = diagnose_screened(rec.signal, rec.fs_hz, rec.shaft_hz, geometry, settings,
                                     speed_signal=rec.speed_rad_s,
                                     breaks=rec.source.get('time_base_breaks', ()))
    except ValueError as exc:
        raise UserError(f'{args.input}: {exc}') from None
    out = d.to_dict() if d is not None else unclear_result(plaus, rec.shaft_hz)
    if not plaus.ok:
        out['plausibility'] = plaus.to_dict()
    out['source'] = {k: rec.source[k] for k in ('file', 'channel', 'fs_hz', 'duration_s')}
    if 'recovery' in rec.source:
        out['source']['recovery'] = rec.source['recovery']
    out['bearing'] = geometry.name
    if args.json:
        print(json.dumps(out))
    else:
        _print_text(rec, d, plaus, out, geometry, settings)
    return 0


def _print_text(rec, d, plaus, out, geometry, settings):
    """The diagnosis as lines for a reader: source, verdict, band, the three families, ISO zone."""
    shaft = f'shaft {d.shaft_hz * 60:.0f} rpm, ' if d is not None else ''
    print(f'{rec.source["file"]}: channel {rec.source["channel"]}, {rec.fs_hz:g} Hz, '
          f'{rec.source["duration_s"]:.2f} s, {shaft}bearing {geometry.name}')
    if 'recovery' in rec.source:
        print(f'recovered: {rec.source["recovery"]}')
    if not plaus.ok:
        print(f'implausible samples: {plaus.describe()}')
    if d is None:
        print('verdict: unclear (confidence 0.00): the clean part is too short to diagnose')
        return
    ff = out['fault_frequencies_hz']
    sp = out['shaft_speed']
    if sp and sp['refined']:
        print(f'shaft speed read from the spectrum: {sp["used_hz"] * 60:.1f} rpm '
              f'(given {sp["given_hz"] * 60:.1f} rpm)')
    print(f'verdict: {d.verdict} (confidence {d.confidence:.2f})')
    print(f'band: {d.band_hz[0]:.0f}-{d.band_hz[1]:.0f} Hz ({d.details["method"]})')
    print(f'fault frequencies: BPFO {ff["bpfo"]:.2f} Hz, BPFI {ff["bpfi"]:.2f} Hz, '
          f'BSF {ff["bsf"]:.2f} Hz, FTF {ff["ftf"]:.2f} Hz')
    for t in ('outer_race', 'inner_race', 'rolling_element'):
        i = out['indicators'][t]
        hs = ', '.join(f'{db:.1f}{"*" if a else ""}' for db, a in
                       zip(i['harmonics_db_over_floor'], i['harmonics_ambiguous']))
        print(f'  {t:16s} found {i["found_hz"]:8.2f} Hz  harmonics dB over floor [{hs}]  '
              f'evidence {i["family_decades"]:.1f} decades{" (significant)" if i["significant"] else ""}, '
              f'support {i["support_decades"]:.1f}')
    print(f'  (* = coincides with a shaft, electrical or other family\'s line, not counted; evidence = '
          f'-log10 p of the own lines, corrected for the spectra; significant from '
          f'{d.details["threshold_decades"]:.1f} = -log10(pfa / 3))')
    for line in out['evidence']:
        print(f'  {line}')
    print(f'velocity RMS 10-1000 Hz: {d.velocity_rms_mm_s:.2f} mm/s, ISO 20816-3 zone {d.iso_zone} '
          f'({settings.machine_group})')
