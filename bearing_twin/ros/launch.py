"""Start a set of the package's nodes as separate processes and stop them cleanly.

What a ROS launch file would do on a full ROS install (the launch package is not available as a wheel):
one process per node, each with its own --ros-args (namespace, parameters file, parameters), stopped
with SIGINT, the signal `ros2 launch` sends on Ctrl-C, then SIGTERM and SIGKILL after a grace period.
The children run in their own sessions so that a Ctrl-C in the terminal reaches only this process,
which then stops them in order and reports how each exited.
"""
from dataclasses import dataclass, field
import json
import os
import signal
import subprocess
import sys
import time

from bearing_twin.errors import UserError

EXECUTABLES = ('twin_node', 'analysis_node', 'rerun_bridge')


@dataclass
class NodeSpec:
    executable: str                      # one of EXECUTABLES
    namespace: str = ''                  # '/line1/motor3'
    params: dict = field(default_factory=dict)
    params_file: str = ''
    node_name: str = ''                  # remaps __node when set
    log_level: str = ''                  # 'warn' quiets a node
    nice: int = 0                        # > 0 yields the CPU to the others (the analysis has slack);
    #                                      < 0 (privileged) gives a node precedence on a busy machine

    def command(self) -> list:
        if self.executable not in EXECUTABLES:
            raise UserError(f'unknown executable {self.executable!r}; known: {", ".join(EXECUTABLES)}')
        cmd = [sys.executable, '-m', f'bearing_twin.ros.{self.executable}', '--ros-args']
        if self.namespace:
            cmd += ['-r', f'__ns:={self.namespace}']
        if self.node_name:
            cmd += ['-r', f'__node:={self.node_name}']
        if self.params_file:
            cmd += ['--params-file', str(self.params_file)]
        for name, value in self.params.items():
            # a YAML flow value: json's lists, strings, numbers and true/false are valid YAML
            cmd += ['-p', f'{name}:={json.dumps(value)}']
        if self.log_level:
            cmd += ['--log-level', self.log_level]
        return cmd


class NodeSet:
    """The running processes of a set of nodes; a context manager that always stops them."""

    def __init__(self, specs, env=None, stdout=None, stderr=None):
        self.specs = list(specs)
        self._env = env
        self._stdout, self._stderr = stdout, stderr
        self.procs = []

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.stop()

    def start(self):
        for spec in self.specs:
            if spec.nice < 0 and os.geteuid() != 0:
                raise UserError(f'{spec.executable}: nice {spec.nice} needs root (CAP_SYS_NICE)')
            self.procs.append(subprocess.Popen(
                spec.command(), env=self._env, stdout=self._stdout, stderr=self._stderr,
                stdin=subprocess.DEVNULL, start_new_session=True,
                preexec_fn=lambda nice=spec.nice: _child_setup(nice)))
        return self

    def exited(self):
        """[(spec, returncode)] of the processes that have ended."""
        return [(s, p.returncode) for s, p in zip(self.specs, self.procs) if p.poll() is not None]

    def wait(self, duration_s=None, poll_s=0.2):
        """Until duration_s passes, a node exits or Ctrl-C; returns the exited [(spec, rc)]."""
        deadline = None if duration_s is None else time.monotonic() + duration_s
        while deadline is None or time.monotonic() < deadline:
            gone = self.exited()
            if gone:
                return gone
            time.sleep(poll_s if deadline is None else max(0.0, min(poll_s, deadline - time.monotonic())))
        return []

    def stop(self, grace_s=10.0) -> list:
        """SIGINT to every node, then SIGTERM, then SIGKILL; returns the return codes in spec order."""
        for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
            alive = [p for p in self.procs if p.poll() is None]
            if not alive:
                break
            for p in alive:
                try:
                    p.send_signal(sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait_s
            for p in alive:
                try:
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        return [p.returncode for p in self.procs]


def _child_setup(nice):
    # a launcher started in the background (`cmd &`) has SIGINT ignored, and children inherit that
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    if nice:
        os.nice(nice)


def ros_environment(domain_id=None, log_dir=None, localhost=True, base=None) -> dict:
    """Environment for child nodes: the venv's Python path, an optional domain and log directory."""
    env = dict(os.environ if base is None else base)
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(int(domain_id))
    if log_dir is not None:
        env['ROS_LOG_DIR'] = str(log_dir)
    if localhost:
        env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env.setdefault('PYTHONUNBUFFERED', '1')
    return env


def run_node(factory, args=None, name='node') -> int:
    """The body of a node executable's main(): init, spin until SIGINT/SIGTERM, shut down, exit code.

    rclpy's own handler turns SIGINT into a KeyboardInterrupt wherever Python happens to be, even inside
    the C++ conversion of a message being taken, which then surfaces as a RuntimeError and a traceback.
    Here the signal only sets a flag; the executor finishes what it is doing and the loop ends (within
    0.1 s). KeyboardInterrupt and ExternalShutdownException still count as a normal exit.
    """
    import threading
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    # `with rclpy.init()` needs rclpy >= 7.2; the Jazzy wheels here are 7.1, whose init returns None
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = factory()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except UserError as exc:
        rclpy.logging.get_logger(name).fatal(str(exc))
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0


class Monitor:
    """An rclpy node in the launching process: watches topics of a running set and sets parameters.

    It has its own context, so it can join the nodes' domain whatever the process's default is.
    """

    def __init__(self, domain_id=None, name='bearing_twin_monitor'):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        self._rclpy = rclpy
        self.context = rclpy.Context()
        kw = {} if domain_id is None else {'domain_id': int(domain_id)}
        rclpy.init(context=self.context, **kw)
        self.node = Node(f'{name}_{os.getpid()}', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self):
        self.node.destroy_node()
        self.executor.shutdown()
        self._rclpy.try_shutdown(context=self.context)

    @staticmethod
    def _name(key, namespace):
        from bearing_twin.wire.topics import TOPICS
        name = TOPICS[key].name
        return name if name.startswith('/') else f'{namespace.rstrip("/")}/{name}'

    def subscribe(self, key, callback, namespace=''):
        from bearing_twin.wire.topics import TOPICS, msg_class, qos_profile
        return self.node.create_subscription(msg_class(TOPICS[key].type), self._name(key, namespace),
                                             callback, qos_profile(key))

    def collect(self, key, namespace=''):
        """Subscribe to a topic of the table; returns the list the messages are appended to."""
        box = []
        self.subscribe(key, box.append, namespace)
        return box

    def publisher(self, key, namespace=''):
        from bearing_twin.wire.topics import TOPICS, msg_class, qos_profile
        return self.node.create_publisher(msg_class(TOPICS[key].type), self._name(key, namespace),
                                          qos_profile(key))

    def spin_until(self, condition, timeout_s):
        """Spin until condition() holds (True) or timeout_s passes (False)."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            left = deadline - time.monotonic()
            if left <= 0:
                return bool(condition())
            self.executor.spin_once(timeout_sec=min(0.05, left))
        return True

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return
            self.executor.spin_once(timeout_sec=min(0.05, left))

    def _call(self, srv_type, service, request, timeout_s):
        client = self.node.create_client(srv_type, service)
        try:
            if not self.spin_until(client.service_is_ready, timeout_s):
                raise UserError(f'service {service} not available after {timeout_s:g} s')
            future = client.call_async(request)
            if not self.spin_until(future.done, timeout_s):
                raise UserError(f'no reply from {service} within {timeout_s:g} s')
            return future.result()
        finally:
            self.node.destroy_client(client)

    def set_parameters(self, node_fqn, timeout_s=20.0, **values):
        """Set parameters of a running node as `ros2 param set` does; [SetParametersResult]."""
        from rclpy.parameter import Parameter
        from rcl_interfaces.srv import SetParameters
        req = SetParameters.Request(parameters=[Parameter(k, value=v).to_parameter_msg()
                                                for k, v in values.items()])
        return self._call(SetParameters, f'{node_fqn}/set_parameters', req, timeout_s).results

    def get_parameters(self, node_fqn, *names, timeout_s=20.0):
        from rclpy.parameter import parameter_value_to_python
        from rcl_interfaces.srv import GetParameters
        res = self._call(GetParameters, f'{node_fqn}/get_parameters',
                         GetParameters.Request(names=list(names)), timeout_s)
        return [parameter_value_to_python(v) for v in res.values]
