"""`bearing-twin up`, `demo` and `bench-realtime` as a user runs them: separate processes, clean stops."""
import re
import signal
import subprocess
import sys

import pytest

from bag_helpers import check_rosbag2
from bearing_twin.bags.reader import open_bag
from bearing_twin.viz.entities import SPECTRUM, VERDICTS
from bearing_twin.viz.readback import read_rrd
from ros_helpers import RosWorld, statuses

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def cli(*args):
    return [sys.executable, '-m', 'bearing_twin.cli.main', *args]


def test_up_starts_the_node_set_and_ctrl_c_stops_it_cleanly(ros_world):
    w = ros_world
    diag = w.collect('diagnostics')
    up = subprocess.Popen(cli('up', '--scenario', 'healthy'), env=w.env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    w.wait(lambda: statuses(diag, '/twin') and statuses(diag, '/bearing'), 60.0,
           'the twin and the analysis node of `up`')
    up.send_signal(signal.SIGINT)               # what Ctrl-C in the terminal sends
    out, _ = up.communicate(timeout=30)
    assert up.returncode == 0, out
    assert 'twin_node exited with 0' in out and 'analysis_node exited with 0' in out, out
    assert 'Traceback' not in out


def test_up_with_duration_exits_0(tmp_path):
    w = RosWorld(tmp_path)
    w.close()
    res = subprocess.run(cli('up', '--duration', '3', '--no-analysis'), env=w.env, capture_output=True,
                         text=True, timeout=90)
    assert res.returncode == 0, res.stdout + res.stderr
    assert 'twin_node exited with 0' in res.stdout


def test_demo_shows_healthy_then_the_outer_race_spall_and_exits_0(tmp_path):
    w = RosWorld(tmp_path)
    w.close()
    out = tmp_path / 'out'
    res = subprocess.run(cli('demo', '--duration', '9', '--fault-at', '4.5', '--domain-id',
                             str(w.domain_id), '--out', str(out)), env=w.env, capture_output=True, text=True,
                         timeout=180)
    assert res.returncode == 0, res.stdout + res.stderr
    lines = res.stdout.splitlines()
    verdict_lines = [ln for ln in lines if ' s  ' in ln and ('healthy ' in ln or 'outer_race' in ln)]
    assert len(verdict_lines) >= 12, res.stdout
    assert any('healthy bearing' in ln and ' healthy ' in ln for ln in verdict_lines)
    assert any('spall present' in ln and 'outer_race' in ln and 'ERROR' in ln for ln in verdict_lines)
    assert 'fault flags there: 0' in res.stdout and 'detection: first outer_race verdict' in res.stdout
    # the spall is flagged within 3 s of its injection (the analysis node's decision at its default pfa)
    delay = re.search(r'detection: first outer_race verdict ([0-9.]+) s after', res.stdout)
    assert delay and float(delay.group(1)) < 3.0, res.stdout
    # the demo records its stack into a bag and writes the rerun recording of it next to the bag
    bag, rrd = out / 'demo.mcap', out / 'demo.rrd'
    check_rosbag2(bag)
    topics = open_bag(bag).topics
    assert {'/bearing/vibration', '/motor/speed', '/diagnostics'} <= set(topics)
    assert f'rerun {rrd}' in res.stdout
    entities = read_rrd(rrd, with_values=False)
    assert VERDICTS in entities and SPECTRUM in entities
    assert entities[VERDICTS].rows >= 12


@pytest.mark.parametrize('args, message', [
    (('demo', '--fault-at', '100'), '--fault-at 100'),
    (('demo', '--fault', 'middle_race'), 'neither a location'),
    (('up', '--scenario', 'nope'), "--scenario 'nope'"),
    (('up', '--duration', '-1'), '--duration -1'),
    (('bench-realtime', '--duration', '1'), '--duration 1'),
    (('bench-realtime', '--chunk-period', '0'), '--chunk-period 0'),
])
def test_bad_input_is_one_error_line_and_exit_2(args, message):
    res = subprocess.run(cli(*args), capture_output=True, text=True, timeout=60)
    assert res.returncode == 2, res.stdout + res.stderr
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and message in err[0] and 'Traceback' not in res.stderr, res.stderr
