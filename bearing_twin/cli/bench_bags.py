"""`bearing-twin bench-bags`: the bag figures of the README, measured on this machine.

1. recorder CPU (% of one core) while the player replays a twin bag at 1x, i.e. the twin's full output
   rate (all five twin topics);  2. the player at 10x real time: messages recorded vs in the bag;
3. `import` of a 10 s CWRU record (in-process time, interpreter start excluded);
4. `simulate` straight to a bag: seconds of computing per simulated second (twin alone for reference).
ROS processes run in a private DDS domain on localhost with logs in a temporary folder.
"""
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HELP = 'measure recorder CPU, player drops at 10x, CWRU import time and simulate-to-bag speed'
TOPICS = ['/bearing/vibration', '/motor/speed', '/motor/torque', '/bearing/friction_torque', '/motor/signals']


def add_arguments(p):
    p.add_argument('--duration-s', type=float, default=5.0,
                   help='simulated seconds in the test bag (default 5)')
    p.add_argument('--cwru', help='CWRU .mat to import (default ../shared/data/cwru/OR007@6_0.mat)')
    p.add_argument('--json', action='store_true', help='print the figures as JSON')


def _env(tmp):
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(random.randint(101, 200)), ROS_LOG_DIR=str(Path(tmp) / 'roslog'),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    return env


def _record_while_playing(bag, rate, tmp, env):
    """Recorder CPU seconds and wall seconds over the playback, and the recorded message count."""
    import psutil
    from bearing_twin.bags.reader import open_bag
    bindir = Path(sys.executable).parent
    out = Path(tmp) / f'rec_{rate:g}x.mcap'
    log = open(Path(tmp) / f'rec_{rate:g}x.log', 'w')
    rec = subprocess.Popen([str(bindir / 'recorder'), '-o', str(out), *TOPICS], stdout=log,
                           stderr=subprocess.STDOUT, env=env)
    try:
        play_log = Path(tmp) / f'play_{rate:g}x.log'
        play = subprocess.Popen([str(bindir / 'player'), str(bag), '--rate', str(rate),
                                 '--wait-subscribers', '30'], stdout=open(play_log, 'w'),
                                stderr=subprocess.STDOUT, env=env)
        proc = psutil.Process(rec.pid)
        # the timed stretch starts when the player, matched with the recorder, starts playing
        while play.poll() is None and 'player: playing' not in play_log.read_text():
            time.sleep(0.01)
        c0, w0 = sum(proc.cpu_times()[:2]), time.monotonic()
        while play.poll() is None and 'player: published' not in play_log.read_text():
            time.sleep(0.01)
        c1, w1 = sum(proc.cpu_times()[:2]), time.monotonic()
        play.wait(timeout=60)
        pout = play_log.read_text()
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=60)
    finally:
        if rec.poll() is None:
            rec.kill()
    return {'cpu_percent_of_core': 100.0 * (c1 - c0) / (w1 - w0), 'wall_s': w1 - w0,
            'recorded': open_bag(out).message_count, 'player': pout.strip().splitlines()[-1:]}


def run(args) -> int:
    from bearing_twin.bags.importer import import_to_bag
    from bearing_twin.bags.reader import open_bag
    from bearing_twin.bags.twin_bag import write_twin_bag
    from bearing_twin.errors import UserError
    from bearing_twin.model.config import load_config
    from bearing_twin.model.twin import Twin
    import psutil
    if not 0.5 <= args.duration_s <= 60:
        raise UserError('--duration-s must be between 0.5 and 60')
    cwru = Path(args.cwru) if args.cwru else \
        Path(__file__).resolve().parents[2].parent / 'shared' / 'data' / 'cwru' / 'OR007@6_0.mat'
    res = {'machine': f'{psutil.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start'}
    with tempfile.TemporaryDirectory(prefix='bench_bags_') as tmp:
        bag = Path(tmp) / 'twin.mcap'
        Twin(load_config(scenario='default')).advance(1000)   # compile the kernels outside the timing
        twin = Twin(load_config(scenario='default'))
        t0 = time.perf_counter()
        write_twin_bag(twin, args.duration_s, bag)
        sim = time.perf_counter() - t0
        info = {'duration_s': args.duration_s, 'messages': open_bag(bag).message_count}
        twin = Twin(load_config(scenario='default'))
        t0 = time.perf_counter()
        n = int(args.duration_s * twin.sample_rate_hz)
        for _ in range(0, n, 1000):
            twin.advance(1000)
        alone = time.perf_counter() - t0
        res['simulate_to_bag'] = {'seconds_per_simulated_second': sim / info['duration_s'],
                                  'twin_alone_seconds_per_simulated_second': alone / info['duration_s'],
                                  'bag_bytes': bag.stat().st_size, 'messages': info['messages']}
        if cwru.is_file():
            t0 = time.perf_counter()
            imp = import_to_bag(cwru, Path(tmp) / 'cwru.mcap')
            res['import_cwru'] = {'file': cwru.name, 'seconds': time.perf_counter() - t0,
                                  'duration_s': imp['duration_s']}
        else:
            res['import_cwru'] = {'skipped': f'{cwru} not found'}
        env = _env(tmp)
        total = open_bag(bag).message_count
        one = _record_while_playing(bag, 1.0, tmp, env)
        ten = _record_while_playing(bag, 10.0, tmp, env)
        res['recorder_1x'] = {**one, 'in_bag': total}
        res['player_10x'] = {**ten, 'in_bag': total, 'dropped': total - ten['recorded']}
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    s, r1, r10 = res['simulate_to_bag'], res['recorder_1x'], res['player_10x']
    print(f'machine: {res["machine"]}')
    print(f'recorder at the twin\'s full rate (1x): {r1["cpu_percent_of_core"]:.1f} % of one core over '
          f'{r1["wall_s"]:.1f} s, {r1["recorded"]}/{r1["in_bag"]} messages')
    print(f'player at 10x: {r10["recorded"]}/{r10["in_bag"]} messages recorded ({r10["dropped"]} dropped) '
          f'in {r10["wall_s"]:.2f} s; recorder {r10["cpu_percent_of_core"]:.1f} % of one core')
    if 'seconds' in res['import_cwru']:
        print(f'import of {res["import_cwru"]["file"]} ({res["import_cwru"]["duration_s"]:.1f} s): '
              f'{res["import_cwru"]["seconds"]:.2f} s')
    print(f'simulate -> bag: {s["seconds_per_simulated_second"]:.3f} s per simulated second (twin alone '
          f'{s["twin_alone_seconds_per_simulated_second"]:.3f}); {s["bag_bytes"] / 1e6:.2f} MB for '
          f'{args.duration_s:g} s')
    return 0
