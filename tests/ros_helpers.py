"""Helpers of the ROS tests: isolated DDS domains, node processes, and a probe node in the test process.

Every test gets its own random ROS_DOMAIN_ID, logs under its tmp directory and localhost-only discovery;
nodes run as separate processes (bearing_twin.ros.launch) and the test talks to them over real DDS.
Waits are for conditions (a match, a message, a verdict), each with a timeout, never fixed sleeps.
"""
import os
import random
import subprocess

import pytest

pytest.importorskip('rclpy')

from bearing_twin.ros.launch import Monitor, NodeSet, NodeSpec, ros_environment  # noqa: E402
from bearing_twin.wire.diagnostics import values_of as diag_values  # noqa: E402, F401

DISCOVERY_TIMEOUT_S = 20.0   # 1 run in 7 takes 2.6 s to discover here (docs/ros.md); the box is shared
OK, WARN, ERROR = b'\x00', b'\x01', b'\x02'


def free_domain_id():
    # random per test so that concurrent runs on this shared machine do not see each other
    return random.SystemRandom().randint(20, 200)


class RosWorld(Monitor):
    """One DDS domain: node processes started in it and a probe node (the Monitor) talking to them."""

    def __init__(self, tmp_path):
        self.domain_id = free_domain_id()
        self.tmp = tmp_path
        log_dir = tmp_path / 'ros_log'
        log_dir.mkdir(exist_ok=True)
        self.env = ros_environment(self.domain_id, log_dir,
                                   base={k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'})
        os.environ['ROS_LOG_DIR'] = str(log_dir)
        os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        super().__init__(self.domain_id, name='probe')
        self.sets = []

    def start(self, *specs, name='nodes'):
        path = self.tmp / f'{name}.log'
        log = open(path, 'w')
        ns = NodeSet(specs, env=self.env, stdout=log, stderr=subprocess.STDOUT).start()
        self.sets.append((ns, path, log))
        return ns

    def log_text(self, ns):
        return next((path.read_text() for s, path, _ in self.sets if s is ns), '')

    def stop(self, ns):
        rcs = ns.stop()
        for s, _, log in self.sets:
            if s is ns:
                log.flush()
        return rcs

    def close(self):
        for ns, _, log in self.sets:
            ns.stop()
            log.close()
        super().close()

    def wait(self, condition, timeout_s, what):
        if not self.spin_until(condition, timeout_s):
            logs = '\n'.join(f'--- {p.name}\n' + p.read_text()[-2000:] for _, p, _ in self.sets)
            pytest.fail(f'timed out after {timeout_s} s waiting for {what}\n{logs}')

    def wait_matched(self, endpoint, timeout_s=DISCOVERY_TIMEOUT_S):
        count = endpoint.get_subscription_count if hasattr(endpoint, 'get_subscription_count') \
            else endpoint.get_publisher_count
        self.wait(lambda: count() > 0, timeout_s, f'a match on {endpoint.topic_name}')




def statuses(arrays, suffix):
    """The DiagnosticStatus entries whose name ends in suffix ('/bearing', '/twin')."""
    return [s for a in arrays for s in a.status if s.name.endswith(suffix)]


def twin_spec(namespace='', **params):
    return NodeSpec('twin_node', namespace=namespace, params=params)


def analysis_spec(namespace='', **params):
    return NodeSpec('analysis_node', namespace=namespace, params=params)
