"""rerun_bridge: the twin and its analysis, live in the rerun viewer (or an .rrd file).

`ros2 run bearing_twin rerun_bridge [--spawn | --connect [ADDR] | --save FILE.rrd] [--ros-args ...]`

Subscribes to the twin's topics and the analysis node's (relative names, so `-r __ns:=/line1/motor3`
follows that twin) and to /diagnostics (only the statuses of its own namespace), and logs everything on
the twin's time line through bearing_twin.viz (the same layout as `bearing-twin view`; the 50 kHz series
decimated for the whole run, the full rate in bursts and for the last 2 s: bearing_twin.viz.rates).
Every second it publishes its own status '<namespace>/rerun_bridge' on /diagnostics: samples logged,
gaps in the vibration stamps, lag (wall clock minus the stamp of the last sample logged: meaningful with
a real-time twin, whose stamps are wall-clock times) and its CPU use. On exit it prints that status as one
JSON line.
motor/speed (chunk means) is followed only until motor/signals arrives, which carries the speed per sample.
"""
import argparse
from collections import deque
import json
import math
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from bearing_twin.errors import UserError
from bearing_twin.percentile import percentile
from bearing_twin.wire.diagnostics import diagnostic_array
from bearing_twin.wire.messages import pointcloud_arrays, stamp_to_ns
from bearing_twin.wire.topics import TOPICS, msg_class, qos_profile
from bearing_twin.viz.logger import TwinLogger
from bearing_twin.viz.markers import DEFAULT_BEARING, geometry
from bearing_twin.viz.rates import Rates
from bearing_twin.viz.sinks import DEFAULT_CONNECT, open_recording
from bearing_twin.viz.verdicts import belongs, status_of

LAG_WINDOW_S = 10.0      # lag percentiles and CPU over the last this many seconds
LATE_S = 1.0             # a lag above this is reported as WARN


def parse_args(argv):
    p = argparse.ArgumentParser(prog='rerun_bridge', description=__doc__.split('\n')[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument('--spawn', action='store_true', help='start a rerun viewer here (needs a desktop)')
    g.add_argument('--connect', nargs='?', const=DEFAULT_CONNECT, metavar='ADDR', default=None,
                   help=f'stream to a running viewer (default {DEFAULT_CONNECT}; HOST:PORT accepted)')
    g.add_argument('--save', metavar='FILE.rrd', help='write a recording file (headless)')
    a = p.parse_args(argv)
    if not (a.spawn or a.connect or a.save):
        p.error('choose where the recording goes: --spawn, --connect [ADDR] or --save FILE.rrd')
    return a


class _Stream:
    """Messages of one chunked topic and the gaps between their stamps (a chunk lost or reordered)."""

    def __init__(self):
        self.messages = self.gaps = 0
        self.first_ns = self.next_ns = None

    def add(self, stamp, t_off) -> int:
        """Count a chunk stamped ``stamp`` (ns) with sample offsets ``t_off`` (s); its end, ns."""
        period = float(t_off[-1] - t_off[0]) / (t_off.size - 1) if t_off.size > 1 else 0.0
        if self.next_ns is not None and period and abs(stamp - self.next_ns) > 0.5e9 * period:
            self.gaps += 1
        if self.first_ns is None:
            self.first_ns = stamp
        self.next_ns = stamp + round((float(t_off[-1]) + period) * 1e9)
        self.messages += 1
        return self.next_ns


class RerunBridge(Node):

    def __init__(self, recording, **kwargs):
        # no parameter services: six fewer entities in every executor wake-up (one per message here);
        # the bridge's parameters are read once, from --ros-args
        kwargs.setdefault('start_parameter_services', False)
        super().__init__('rerun_bridge', **kwargs)

        d = self.declare_parameter
        self._bearing_param = str(d('bearing', '').value)   # '' -> the verdicts' bearing, else 6203_paper
        if self._bearing_param:
            geometry(self._bearing_param)                  # unknown designation: UserError now
        n_harmonics = int(d('n_harmonics', 3).value)
        batch_s = float(d('batch_s', 0.2).value)
        if not 0.0 <= batch_s <= 2.0:
            raise UserError(f'batch_s={batch_s}: must be between 0 and 2 s')
        status_period_s = float(d('status_period_s', 1.0).value)
        # full rate for full_rate_burst_s of every full_rate_period_s, and for the last recent_s at exit
        default = Rates()
        rates = Rates(period_s=float(d('full_rate_period_s', default.period_s).value),
                      burst_s=float(d('full_rate_burst_s', default.burst_s).value),
                      recent_s=float(d('recent_s', default.recent_s).value))
        if rates.period_s <= 0 or rates.burst_s < 0 or rates.recent_s < 0:
            raise UserError(f'full_rate_period_s={rates.period_s} must be > 0, full_rate_burst_s and '
                            f'recent_s >= 0')
        self._ns = self.get_namespace().rstrip('/')
        self._rec = recording
        self._log = TwinLogger(recording, batch_s=batch_s, n_harmonics=n_harmonics, rates=rates)
        subs = {}
        for key, cb in (('vibration', self._on_vibration), ('signals', self._on_signals),
                        ('speed', self._on_speed), ('envelope_spectrum', self._on_spectrum),
                        ('diagnostics', self._on_diagnostics)):
            t = TOPICS[key]
            subs[key] = self.create_subscription(msg_class(t.type), t.name, cb, qos_profile(key))
        # motor/speed (chunk means) is dropped once motor/signals shows up: signals carry the speed
        # sample by sample, and one subscription less is a third fewer executor wake-ups
        self._speed_sub = subs['speed']
        self._diag = self.create_publisher(DiagnosticArray, TOPICS['diagnostics'].name,
                                           qos_profile('diagnostics'))
        self._vib, self._sig = _Stream(), _Stream()
        self._lags = deque()          # (wall s, lag s)
        self._cpu = deque()           # (wall s, process cpu s)
        self._first_wall = self._first_cpu = None
        self._shaft_by_end = {}       # window_end_ns -> shaft_hz of the analysis verdicts
        self._last_shaft = None
        self._last_speed = None
        self._verdict_bearing = None
        self.create_timer(status_period_s, self._on_timer)
        self.get_logger().info(f'following namespace {self._ns or "/"}; bearing '
                               f'{self._bearing_param or "from the verdicts (default 6203_paper)"}')

    # ------------------------------------------------------------ inputs

    def _arrays(self, msg, what):
        """The cloud's columns, or None (logged once per topic) for a malformed layout."""
        try:
            return pointcloud_arrays(msg)
        except UserError as exc:
            self.get_logger().warning(f'{what}: {exc}; message skipped', once=True)
            return None, None

    def _on_vibration(self, msg):
        stamp, cols = self._arrays(msg, 'vibration')
        if cols is None:
            return
        if 't_offset' not in cols or cols['t_offset'].size == 0:
            return
        self._log.vibration(stamp, cols)
        now = time.time()
        if self._first_wall is None:
            self._first_wall, self._first_cpu = now, time.process_time()
        end_ns = self._vib.add(stamp, cols['t_offset'])
        self._lags.append((now, now - end_ns * 1e-9))
        while self._lags and self._lags[0][0] < now - LAG_WINDOW_S:
            self._lags.popleft()

    def _on_signals(self, msg):
        stamp, cols = self._arrays(msg, 'signals')
        if cols is None:
            return
        if 't_offset' not in cols or cols['t_offset'].size == 0:
            return
        self._log.signals(stamp, cols)
        self._sig.add(stamp, cols['t_offset'])
        if 'speed' in cols and cols['speed'].size:
            self._last_speed = float(cols['speed'].mean())
        if self._speed_sub is not None:
            self.destroy_subscription(self._speed_sub)
            self._speed_sub = None

    def _on_speed(self, msg):
        if self._speed_sub is None:
            return      # a message taken just before the subscription went
        self._last_speed = float(msg.twist.angular.z)
        self._log.speed_mean(stamp_to_ns(msg.header.stamp), self._last_speed)

    def _on_spectrum(self, msg):
        stamp, cols = self._arrays(msg, 'envelope spectrum')
        if cols is None:
            return
        if 'frequency' not in cols or 'amplitude' not in cols:
            return
        shaft = self._shaft_by_end.get(stamp, self._last_shaft)
        if shaft is None and self._last_speed:
            shaft = self._last_speed / (2 * math.pi)
        bearing = self._bearing_param or self._verdict_bearing or DEFAULT_BEARING
        self._log.spectrum(stamp, cols['frequency'], cols['amplitude'], geometry(bearing), shaft)

    def _on_diagnostics(self, msg):
        stamp = stamp_to_ns(msg.header.stamp)
        for st in map(status_of, msg.status):
            if st.kind not in ('bearing', 'twin') or not belongs(st, self._ns):
                continue
            self._log.status(stamp, st)
            shaft = st.number('shaft_hz')
            if st.kind == 'bearing' and shaft:
                self._last_shaft = shaft
                end = st.values.get('window_end_ns', '')
                if end.isdigit():
                    self._shaft_by_end[int(end)] = shaft
                    while len(self._shaft_by_end) > 20:
                        self._shaft_by_end.pop(next(iter(self._shaft_by_end)))
                self._verdict_bearing = st.values.get('bearing') or self._verdict_bearing

    # ------------------------------------------------------------ own status

    def report(self) -> dict:
        now, cpu = time.time(), time.process_time()
        self._cpu.append((now, cpu))
        while len(self._cpu) > 2 and self._cpu[1][0] <= now - LAG_WINDOW_S:
            self._cpu.popleft()
        lags = [lag for _, lag in self._lags]
        w0, c0 = self._cpu[0]
        rows = self._log.rows
        return {
            'vibration_messages': self._vib.messages, 'gaps': self._vib.gaps,
            'vibration_first_ns': self._vib.first_ns or 0, 'vibration_end_ns': self._vib.next_ns or 0,
            'vibration_samples_logged': rows.get('twin/accel', 0),
            'vibration_decimated_logged': rows.get('twin/accel_decimated', 0),
            'signals_messages': self._sig.messages, 'signals_gaps': self._sig.gaps,
            'signals_first_ns': self._sig.first_ns or 0, 'signals_end_ns': self._sig.next_ns or 0,
            'signals_samples_logged': rows.get('twin/speed_decimated', 0),
            'spectra': self._log.spectra, 'verdicts': self._log.verdicts,
            'lag_last_ms': (self._lags[-1][1] if self._lags else 0.0) * 1e3,
            'lag_p50_ms': percentile(lags, 50, 0.0) * 1e3, 'lag_p99_ms': percentile(lags, 99, 0.0) * 1e3,
            'lag_max_ms': (max(lags) if lags else 0.0) * 1e3,
            'cpu_percent': 100 * (cpu - self._first_cpu) / (now - self._first_wall)
            if self._first_wall and now > self._first_wall else 0.0,
            'cpu_percent_recent': 100 * (cpu - c0) / (now - w0) if now > w0 else 0.0,
        }

    def _on_timer(self):
        self._log.flush()        # nothing stays buffered when the twin pauses
        r = self.report()
        late = self._lags and self._lags[-1][1] > LATE_S
        gaps = self._vib.gaps + self._sig.gaps
        level = DiagnosticStatus.WARN if (gaps or late) else DiagnosticStatus.OK
        message = 'waiting for bearing/vibration' if not self._vib.messages else (
            'behind the twin' if late else (f'{self._vib.gaps} gap(s) in the vibration, '
                                            f'{self._sig.gaps} in the signals' if gaps else 'following'))
        self._diag.publish(diagnostic_array(self.get_clock().now().nanoseconds, level,
                                            f'{self._ns}/rerun_bridge', message,
                                            self.get_fully_qualified_name(), r))

    def close(self):
        self._log.flush(final=True)
        self._rec.flush()


def main(args=None):
    import signal
    import threading
    from rclpy.signals import SignalHandlerOptions
    from rclpy.utilities import remove_ros_args
    argv = remove_ros_args(args if args is not None else sys.argv)[1:]
    opts = parse_args(argv)
    # SIGINT/SIGTERM only set a flag: rclpy's own handler raises KeyboardInterrupt wherever Python is,
    # even inside the conversion of a message being taken (a RuntimeError and a traceback); the loop
    # below ends within 0.1 s instead, and the file is finished (as bearing_twin.ros.launch.run_node)
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = rec = None
    rc = 0
    try:
        rec = open_recording(save=opts.save, connect=opts.connect, spawn=opts.spawn, name='bearing-twin live')
        node = RerunBridge(rec)
        executor = rclpy.executors.SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except UserError as exc:
        print(f'rerun_bridge: error: {exc}', file=sys.stderr)
        rc = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.close()
            print(json.dumps({'rerun_bridge': node.report()}), flush=True)
            node.destroy_node()
        if rec is not None:
            rec.disconnect()
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return rc


if __name__ == '__main__':
    raise SystemExit(main())
