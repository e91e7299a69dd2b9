"""`bearing-twin import`: a real measurement (CWRU .mat, CSV, WAV) into an MCAP bag."""
import sys
import time

HELP = 'import a measured vibration recording (CWRU .mat, CSV, WAV) into an MCAP bag'


def add_arguments(p):
    p.add_argument('input', help='recording: .mat (CWRU), .csv or .wav')
    p.add_argument('--out', required=True, help='bag to write (.mcap)')
    p.add_argument('--channel', help='.mat: DE (default), FE, BA or a variable name; CSV: column name; '
                                      'WAV: channel index')
    p.add_argument('--fs', type=float, help='sampling rate in Hz (CSV without a time column; overrides)')
    p.add_argument('--rpm', type=float, help='shaft speed in rpm (overrides or supplies the file\'s)')
    p.add_argument('--units', choices=['g', 'm/s^2'],
                   help='CSV acceleration units (default: from the column name, else g, stated)')
    p.add_argument('--scale', type=float, help='WAV: m/s^2 at full scale (required for WAV)')
    p.add_argument('--speed-column',
                   help='CSV: column with the shaft speed (name ending _rpm: rpm, else rad/s)')
    p.add_argument('--chunk-s', type=float, default=0.1, help='seconds of samples per message (default 0.1)')


def run(args) -> int:
    from bearing_twin.bags.importer import import_to_bag
    t0 = time.perf_counter()
    res = import_to_bag(args.input, args.out, chunk_s=args.chunk_s, channel=args.channel, fs=args.fs,
                        rpm=args.rpm, units=args.units, scale=args.scale, speed_column=args.speed_column)
    for note in res['notes']:
        print(f'bearing-twin import: note: {note}', file=sys.stderr)
    print(f'{res["out"]}: {res["samples"]} samples ({res["duration_s"]:.2f} s at {res["fs_hz"]:g} Hz) '
          f'of {res["channel"]} [{res["units"]}], speed {res["speed"]}, {res["messages"]} messages, '
          f'{time.perf_counter() - t0:.2f} s')
    return 0
