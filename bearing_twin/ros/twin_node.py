"""twin_node: the motor and its bearing as a ROS 2 node that behaves like a machine with sensors.

Every tick advances the model by one chunk (chunk_period_s) and publishes it (topics in
msg_config/topics.yaml). Ticks are due at t0 + k * chunk_period on the monotonic clock, so the schedule
cannot drift; a late tick computes every chunk that is due, back to back, so no sample is dropped or
repeated and the stamps of consecutive chunks are contiguous (stamp = start + sample index / rate).
With realtime false the node runs as fast as it can and publishes /clock.
"""
from fractions import Fraction
import math
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from diagnostic_msgs.msg import DiagnosticStatus
from std_msgs.msg import Float64

from bearing_twin.errors import UserError
from bearing_twin.percentile import nearest_rank
from bearing_twin.ros import node_params
from bearing_twin.ros.launch import run_node
from bearing_twin.wire.diagnostics import diagnostic_array
from bearing_twin.wire.messages import chunk_messages, clock_message
from bearing_twin.wire.topics import TOPICS, msg_class, qos_profile

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


class LagHistogram:
    """Tick lags since start in 0.1 ms bins (up to 2 s, then one overflow bin): bounded memory and a
    cheap percentile however long the node runs; the maximum is kept exactly."""

    BIN_S = 1e-4
    BINS = 20000

    def __init__(self):
        self.counts = [0] * (self.BINS + 1)
        self.n = 0
        self.max = 0.0
        self.last = 0.0

    def add(self, lag):
        self.counts[min(self.BINS, max(0, int(lag / self.BIN_S)))] += 1
        self.n += 1
        self.max = max(self.max, lag)
        self.last = lag

    def percentile(self, q):
        """Upper edge of the bin holding the q-th percentile by nearest rank (bearing_twin.percentile),
        at most the largest lag (s); 0 before the first tick."""
        if not self.n:
            return 0.0
        need, seen = nearest_rank(q, self.n), 0
        for i, c in enumerate(self.counts):
            seen += c
            if seen >= need:
                return min(self.max, (i + 1) * self.BIN_S)
        return self.max


class TwinNode(Node):

    def __init__(self, **kwargs):
        super().__init__('twin_node', **kwargs)
        from bearing_twin.model.twin import Twin

        self._s = node_params.declare_twin_parameters(self)
        self._twin = Twin(self._s.config, seed=self._s.seed)
        self._make_twin = lambda: Twin(self._s.config, seed=self._s.seed)
        fs = self._twin.sample_rate_hz
        self._fs = Fraction(str(fs))
        self._n = int(round(self._s.chunk_period_s * fs))
        if self._n < 1:
            raise UserError(f'chunk_period_s={self._s.chunk_period_s}: shorter than one sample at {fs} Hz')
        self._chunk_s = self._n / fs
        self._decimation = max(1, int(round(fs / self._s.signals_rate_hz)))
        self._apply_initial_operating_point()

        self._pub = {key: self.create_publisher(msg_class(TOPICS[key].type), TOPICS[key].name,
                                                qos_profile(key))
                     for key in ('vibration', 'speed', 'torque', 'friction_torque', 'signals',
                                 'diagnostics', 'clock')}
        self.create_subscription(Float64, TOPICS['cmd_speed'].name, self._on_cmd_speed,
                                 qos_profile('cmd_speed'))
        self.create_subscription(Float64, TOPICS['cmd_load'].name, self._on_cmd_load,
                                 qos_profile('cmd_load'))
        self.add_on_set_parameters_callback(self._on_set_parameters)

        # bookkeeping for the health status and the benchmark
        self._chunks = 0
        self._lags = LagHistogram()
        self._late = 0
        self._late_reported = 0
        self._numerics_failures = 0
        self._ignored_commands = 0
        self._refused_commands = 0
        self._last_problem = ''
        self._status_level = OK
        self._stamp0_ns = self.get_clock().now().nanoseconds
        self._faults_since_ns = self._stamp0_ns   # stamp of the first sample with the current faults
        self._health_due = False
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._t0 = None    # the schedule starts at the first tick, when the executor spins
        self._cpu0 = time.process_time()
        period = self._chunk_s if self._s.realtime else 0.0
        self._tick_timer = self.create_timer(period, self._on_tick, clock=self._steady)
        self.create_timer(self._s.health_period_s, self._publish_health, clock=self._steady)
        self.get_logger().info(
            f'{self._n} samples per chunk at {fs:g} Hz ({self._chunk_s * 1e3:g} ms), '
            f'{"real time" if self._s.realtime else "as fast as possible, /clock"}, '
            f'faults: {", ".join(map(str, self._s.faults)) or "none"}')

    # ------------------------------------------------------------ set-up

    def _apply_initial_operating_point(self):
        s = self._s
        self._twin.set_faults(s.faults)
        self._faults = list(s.faults)
        # the parameters show what the twin runs with (the configuration's values where none was given)
        self.set_parameters([
            Parameter('faults', Parameter.Type.STRING_ARRAY, [str(f) for f in s.faults]),
            Parameter('speed_setpoint_rad_s', Parameter.Type.DOUBLE, float(s.config.speed_setpoint_rad_s)),
            Parameter('load_torque_n_m', Parameter.Type.DOUBLE, float(s.config.load_torque_n_m))])

    # ------------------------------------------------------------ ticks

    def _due_chunks(self):
        if not self._s.realtime:
            return 1
        if self._t0 is None:
            # chunk 0 due now and chunk 1 at the timer's next call: the schedule keeps the timer's phase
            until_next = (self._tick_timer.time_until_next_call() or 0) * 1e-9
            self._t0 = time.monotonic() + until_next - 2 * self._chunk_s
        # 0.5 ms tolerance: the rcl timer started a few microseconds after _t0
        elapsed = time.monotonic() - self._t0 + 5e-4
        return int(elapsed // self._chunk_s) - self._chunks

    def _on_tick(self):
        for _ in range(min(self._due_chunks(), self._s.max_catch_up_chunks)):
            self._step()

    def _step(self):
        k = self._chunks
        stamp_ns = self._chunk_stamp_ns(k)
        out = self._advance()
        for key, msg in chunk_messages(out, stamp_ns, self._s.frame_id, self._decimation):
            self._pub[key].publish(msg)
        self._chunks = k + 1
        if not self._s.realtime or self._s.publish_clock:
            end_ns = self._chunk_stamp_ns(self._chunks)
            self._pub['clock'].publish(clock_message(end_ns))
        if self._s.realtime:
            lag = time.monotonic() - (self._t0 + self._chunks * self._chunk_s)
            self._lags.add(lag)
            if lag > self._chunk_s:
                self._late += 1
        if k == 0 or self._health_due:
            self._health_due = False
            self._publish_health()   # stamp0_ns (faults_since_ns) before any verdict on that data exists

    def _chunk_stamp_ns(self, k):
        """Stamp of chunk k's first sample: exact in integer ns, so chunks stay contiguous."""
        return self._stamp0_ns + round(Fraction(k * self._n * 1_000_000_000) / self._fs)

    def _advance(self):
        """One chunk; a numerical failure is reported as ERROR and the twin carries on."""
        try:
            out = self._twin.advance(self._n)
        except (FloatingPointError, ArithmeticError, ValueError) as exc:
            # Not expected (the model resets itself on a NaN state): rebuild rather than die, same settings.
            self._numerics_failure(f'model raised {type(exc).__name__}: {exc}; twin rebuilt')
            speed, load = self._twin_setpoints()
            self._twin = self._make_twin()
            self._twin.set_faults(self._faults)
            self._twin.set_speed_setpoint(speed)
            self._twin.set_load_torque(load)
            out = self._twin.advance(self._n)
        if not self._twin.healthy_numerics:
            self._numerics_failure(f'non-finite model state at t={self._twin.time_s:.6f} s; reset to the '
                                   f'last good state ({self._twin.numerical_resets} reset(s) so far)')
        return out

    def _twin_setpoints(self):
        return (self.get_parameter('speed_setpoint_rad_s').value,
                self.get_parameter('load_torque_n_m').value)

    def _numerics_failure(self, text):
        self._numerics_failures += 1
        self.get_logger().error(text)
        self._problem(ERROR, text)

    # ------------------------------------------------------------ commands and parameters

    def _on_cmd_speed(self, msg):
        self._command('speed_setpoint_rad_s', msg.data)

    def _on_cmd_load(self, msg):
        self._command('load_torque_n_m', msg.data)

    def _command(self, name, value):
        if not math.isfinite(value):
            self._ignored_commands += 1
            text = f'{name}: ignored a non-finite command ({value})'
            self.get_logger().warning(text)
            self._problem(WARN, text)
            return
        result = self.set_parameters([Parameter(name, Parameter.Type.DOUBLE, float(value))])[0]
        if not result.successful:
            self._refused_commands += 1
            self.get_logger().warning(f'command refused: {result.reason}')
            self._problem(WARN, f'command refused: {result.reason}')

    def _on_set_parameters(self, params):
        """Run-time changes go to the model, which validates them; the first refusal undoes the rest."""
        undo = []
        try:
            for p in params:
                if p.name == 'faults':
                    faults = node_params.parse_faults(p.value)
                    old, old_since = self._faults, self._faults_since_ns
                    self._twin.set_faults(faults)
                    self._faults = faults
                    # the next chunk is the first computed with them: its first sample's stamp
                    self._faults_since_ns = self._chunk_stamp_ns(self._chunks)
                    self._health_due = True    # listeners learn it at once, not at the next period
                    undo.append(lambda old=old, since=old_since: (
                        self._twin.set_faults(old), setattr(self, '_faults', old),
                        setattr(self, '_faults_since_ns', since)))
                    self.get_logger().info(
                        f'faults: {", ".join(map(str, faults)) or "none"}')
                elif p.name in ('speed_setpoint_rad_s', 'load_torque_n_m'):
                    if p.type_ not in (Parameter.Type.DOUBLE, Parameter.Type.INTEGER):
                        raise UserError(f'{p.name}: expected a number, got {p.type_.name.lower()}')
                    node_params.finite(p.name, p.value)
                    setter = self._twin.set_speed_setpoint if p.name == 'speed_setpoint_rad_s' \
                        else self._twin.set_load_torque
                    old = self.get_parameter(p.name).value
                    setter(float(p.value))
                    if old is not None:
                        undo.append(lambda setter=setter, old=old: setter(float(old)))
        except UserError as exc:
            for u in reversed(undo):
                u()
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ health

    def _problem(self, level, text):
        self._status_level = max(self._status_level, level)
        self._last_problem = text
        self._publish_health()

    def _publish_health(self):
        lags = self._lags
        sim_s = self._chunks * self._chunk_s
        cpu = time.process_time() - self._cpu0
        level = self._status_level
        late_now = self._late - self._late_reported
        self._late_reported = self._late
        message = self._last_problem or 'running'
        if late_now and level == OK:
            # late but caught up: nothing was dropped, the stream is just behind for a moment
            level = WARN
            message = f'{late_now} tick(s) later than one chunk since the last report; caught up'
        values = {
            'chunks': self._chunks, 'samples': self._chunks * self._n, 'sim_time_s': sim_s,
            'chunk_period_s': self._chunk_s, 'sample_rate_hz': float(self._fs),
            'realtime': self._s.realtime,
            'lag_p50_ms': lags.percentile(50) * 1e3, 'lag_p99_ms': lags.percentile(99) * 1e3,
            'lag_max_ms': lags.max * 1e3, 'lag_last_ms': lags.last * 1e3,
            'late_chunks': self._late,
            'cpu_s': cpu, 'cpu_per_sim_s': cpu / sim_s if sim_s else 0.0,
            'numerics': 'ok' if self._numerics_failures == 0 else
                        f'{self._numerics_failures} failure(s), recovered',
            'numerics_failures': self._numerics_failures,
            'ignored_commands': self._ignored_commands, 'refused_commands': self._refused_commands,
            'speed_setpoint_rad_s': self.get_parameter('speed_setpoint_rad_s').value,
            'load_torque_n_m': self.get_parameter('load_torque_n_m').value,
            'faults': '; '.join(map(str, self._faults)) or 'none',
            'faults_since_ns': self._faults_since_ns,
            'stamp0_ns': self._stamp0_ns,
        }
        self._pub['diagnostics'].publish(diagnostic_array(
            self.get_clock().now().nanoseconds, level, f'{self.get_namespace().rstrip("/")}/twin', message,
            self.get_fully_qualified_name(), values))
        # a problem is reported once at its level; the status returns to OK afterwards
        self._status_level = OK
        self._last_problem = ''


def main(args=None):
    return run_node(TwinNode, args, 'twin_node')


if __name__ == '__main__':
    raise SystemExit(main())
