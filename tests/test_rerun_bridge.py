"""rerun_bridge as a separate process over real DDS, next to a real twin_node and analysis_node.

Each test has its own random ROS_DOMAIN_ID, logs in its tmp directory and localhost-only discovery;
waits are for conditions (a status, a count) with timeouts, never fixed sleeps. The .rrd the bridge
writes is read back (bearing_twin.viz.readback) and compared with what the bridge says it received.
"""
import os
import random
import subprocess
import sys

import pytest

pytest.importorskip('rclpy')
pytestmark = [pytest.mark.ros, pytest.mark.slow]

from bearing_twin.cli.bench_rerun import (DiagnosticsProbe, follow_twin, start_bridge,  # noqa: E402
                                          stop_bridge)
from bearing_twin.ros.launch import NodeSet, NodeSpec, ros_environment  # noqa: E402
from bearing_twin.viz import entities as E  # noqa: E402
from bearing_twin.viz.blueprint import VERDICT_LINE_CHARS  # noqa: E402
from bearing_twin.viz.readback import blueprint_layout, covered, read_rrd  # noqa: E402

FOLLOW_S = 30.0
CHUNKS_PER_S = 50            # the twin publishes one 20 ms chunk per topic at 50 Hz


@pytest.mark.timeout(300)     # 39 s here under load; the 120 s default would cut it on a busier machine
def test_bridge_keeps_up_with_the_real_time_twin_for_30_s(tmp_path, monkeypatch):
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros_log'))
    f = follow_twin(FOLLOW_S, tmp_path)
    first, last, done = f['bridge_first'], f['bridge'], f['exit']
    assert f['exit_code'] == 0 and done is not None, (tmp_path / 'bridge.log').read_text()
    # every chunk arrived: no gap in the vibration stamps, and as many chunks as 30 s of twin make
    assert int(done['gaps']) == 0
    received = int(last['vibration_messages']) - int(first['vibration_messages'])
    twin_made = int(f['twin']['chunks']) - int(f['twin_first']['chunks'])
    assert received >= 0.9 * FOLLOW_S * CHUNKS_PER_S
    assert abs(received - twin_made) <= 2 * CHUNKS_PER_S      # the two statuses are up to 1 s apart
    # not falling behind: over the last 10 s the newest sample is logged within 1 s of its stamp
    assert float(last['lag_p99_ms']) < 1000 and float(last['lag_last_ms']) < 1000, last
    # the recording holds exactly what the bridge logged, and the analysis: of 1000 samples per chunk,
    # every one decimated to 5 kHz (the filter's half length waits at the end) and the full rate in the
    # bursts (0.5 s in 10 s) and the last 2 s
    rrd = read_rrd(f['rrd'], with_values=False)
    n = int(done['vibration_messages'])
    full = int(done['vibration_samples_logged'])
    assert rrd[E.ACCEL.path].rows == rrd[E.DISP.path].rows == full
    assert 2.0 * 50000 <= full <= (2.0 + 0.5 * (n / CHUNKS_PER_S / 10 + 1)) * 50000 < 1000 * n
    assert rrd[E.ACCEL.decimated_path].rows == int(done['vibration_decimated_logged'])
    assert abs(int(done['vibration_decimated_logged']) - 100 * n) <= 40    # the filter: 365 taps, 36 outputs
    # motor/signals: 100 samples per chunk, none lost in between; the two topics are matched by discovery
    # and taken at Ctrl-C independently, so their first and last chunks may differ, by well under 1 s
    assert int(done['signals_gaps']) == 0
    assert rrd[E.SPEED.decimated_path].rows == int(done['signals_samples_logged'])
    assert abs(int(done['signals_samples_logged']) - 10 * int(done['signals_messages'])) <= 40
    for edge in ('first', 'end'):
        skew_s = (int(done[f'signals_{edge}_ns']) - int(done[f'vibration_{edge}_ns'])) * 1e-9
        assert abs(skew_s) < 1.0, (edge, skew_s)
    assert int(done['signals_messages']) >= n - CHUNKS_PER_S
    assert rrd[E.SPECTRUM].rows == int(done['spectra']) >= 0.8 * FOLLOW_S / 0.5
    # each spectrum's verdict is logged at its stamp; the two topics are matched by discovery and
    # taken at Ctrl-C independently, so one window at either end may have only one of them
    spectra, verdicts = set(rrd[E.SPECTRUM].time_ns().tolist()), set(rrd[E.VERDICTS].time_ns().tolist())
    inside = {t for t in spectra if min(verdicts) <= t <= max(verdicts)}
    assert inside <= verdicts and len(spectra - inside) <= 2
    assert set(E.MARKER_PATHS) <= set(rrd)
    assert float(last['cpu_percent_recent']) < 60      # the benchmark figure is in docs/rerun.md


def test_bridge_follows_the_twin_of_its_own_namespace_only(tmp_path, monkeypatch):
    """Twin and analysis in /line1/motor3; one bridge there, one in the root namespace."""
    ns = '/line1/motor3'
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros_log'))
    domain = random.SystemRandom().randint(20, 200)
    env = ros_environment(domain, tmp_path / 'ros_log',
                          base={k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'})
    probe = DiagnosticsProbe(domain, name='test_probe')
    bridges = []
    try:
        with open(tmp_path / 'nodes.log', 'w') as log, NodeSet(
                [NodeSpec('twin_node', namespace=ns), NodeSpec('analysis_node', namespace=ns)],
                env=env, stdout=log, stderr=subprocess.STDOUT) as nodes:
            bridges = [start_bridge(tmp_path / 'mine.rrd', env, tmp_path / 'mine.log', ns),
                       start_bridge(tmp_path / 'root.rrd', env, tmp_path / 'root.log')]
            procs = nodes.procs + bridges
            # the namespaced bridge has logged two verdicts and vibration (DDS matches each of its
            # subscriptions on its own: the verdicts may come first); the root one is up and has seen
            # no vibration
            probe.spin_until(lambda: int(probe.value(f'{ns}/rerun_bridge', 'verdicts')) >= 2
                             and int(probe.value(f'{ns}/rerun_bridge', 'vibration_messages')) > 0, 90,
                             'two verdicts and vibration logged by the namespaced bridge', procs)
            probe.spin_until(lambda: probe.value('/rerun_bridge', 'vibration_messages') == '0', 30,
                             'a status of the root bridge', procs)
            assert [stop_bridge(b) for b in bridges] == [0, 0]
    finally:
        for b in bridges:
            stop_bridge(b, timeout_s=5)
        probe.close()
    mine, root = read_rrd(tmp_path / 'mine.rrd'), read_rrd(tmp_path / 'root.rrd')
    assert mine[E.ACCEL.path].rows > 0 and mine[E.VERDICTS].rows >= 2
    texts = [t[0] for t in mine[E.VERDICTS].values('TextLog:text')]
    assert all(t.startswith('outer_race fault') or t.startswith('filling') for t in texts), texts
    # the namespaced twin's recording has the same verdict view, and its lines fit it whole
    views = blueprint_layout(tmp_path / 'mine.rrd')['views'].values()
    log = next(v for v in views if v['class'] == 'TextLog')
    assert log['contents'] == [E.VERDICTS, E.HEALTH] and covered(E.VERDICTS, log['contents'])
    assert log['properties']['TextLogColumns']['text_log_columns'] == ['loglevel', 'body']
    assert max(map(len, texts)) <= VERDICT_LINE_CHARS
    # the root bridge saw neither the namespaced topics nor the namespaced statuses on /diagnostics
    assert not {E.ACCEL.path, E.VERDICTS, E.HEALTH, E.SPECTRUM} & set(root), sorted(root)


@pytest.mark.parametrize('args, message', [
    ([], 'choose where the recording goes'),
    (['--save', '/nonexistent/dir/x.rrd'], 'output directory does not exist'),
    (['--save', 'x.txt'], 'must end in .rrd'),
])
def test_bridge_refuses_a_bad_sink_with_one_line(args, message, tmp_path):
    env = {'ROS_LOG_DIR': str(tmp_path), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'ROS_DOMAIN_ID': '201'}
    r = subprocess.run([sys.executable, '-m', 'bearing_twin.ros.rerun_bridge', *args], cwd=tmp_path,
                       env={**os.environ, **env}, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = [x for x in r.stderr.splitlines() if 'error' in x]
    assert len(lines) == 1 and message in lines[0] and 'Traceback' not in r.stderr, r.stderr
