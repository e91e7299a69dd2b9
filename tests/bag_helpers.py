"""Subprocess and ROS helpers for the bag tests: isolated DDS domains, CLI runs, the rosbag2 checker."""
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / 'shared'
CWRU = SHARED / 'data' / 'cwru'
CHECKER = SHARED / 'tools' / 'check_rosbag2_compat.py'
BIN = Path(sys.executable).parent


def need_shared(path=SHARED):
    if not Path(path).exists():
        pytest.skip(f'{path} is absent (../shared beside the repository holds the data and tools)')
    return Path(path)


def check_rosbag2(path):
    """Read the bag with the independent reader rosbags (agreeing with this package's reader), then run
    ../shared/tools/check_rosbag2_compat.py on it; fail the test with its output if it objects."""
    compare_with_rosbags(path)
    need_shared(CHECKER)
    r = subprocess.run([sys.executable, str(CHECKER), str(path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr


def compare_with_rosbags(path):
    """Every message of the bag decoded by rosbags (its own MCAP reader and CDR decoder, ROS 2 Jazzy
    types): the same topics, types and message counts as this package's reader, the same header stamps,
    and the same samples in every PointCloud2 (decoded from rosbags' fields, not by this package)."""
    import numpy as np
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    from bearing_twin.bags.reader import deserialize, open_bag
    from bearing_twin.wire.messages import pointcloud_arrays, stamp_to_ns

    store = get_typestore(Stores.ROS2_JAZZY)
    theirs = {}
    with Reader(Path(path)) as r:
        types = {c.topic: c.msgtype for c in r.connections}
        for conn, _, raw in r.messages():
            theirs.setdefault(conn.topic, []).append(store.deserialize_cdr(raw, conn.msgtype))
    bag = open_bag(path)
    assert types == {t: i.type for t, i in bag.topics.items()}, (types, bag.topics)
    assert {t: len(m) for t, m in theirs.items()} == {t: i.message_count for t, i in bag.topics.items()
                                                      if i.message_count}
    numpy_of = {7: '<f4', 8: '<f8'}                  # PointField FLOAT32, FLOAT64: what the package writes
    for raw, msg in zip(bag.messages(), _in_log_order(bag, theirs)):
        ours = deserialize(bag, raw)
        if hasattr(msg, 'header'):
            assert stamp_to_ns(ours.header.stamp) == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        if types[raw.topic] == 'sensor_msgs/msg/PointCloud2':
            _, cols = pointcloud_arrays(ours)
            records = np.frombuffer(bytes(msg.data), dtype=np.dtype({
                'names': [f.name for f in msg.fields], 'formats': [numpy_of[f.datatype] for f in msg.fields],
                'offsets': [f.offset for f in msg.fields], 'itemsize': msg.point_step}))
            assert records.size == msg.width * msg.height
            for f in msg.fields:
                assert np.array_equal(records[f.name], cols[f.name]), (raw.topic, f.name)
    return theirs


def _in_log_order(bag, theirs):
    """rosbags' messages in the order of this package's reader (per topic, in file order)."""
    nxt = {t: iter(m) for t, m in theirs.items()}
    for raw in bag.messages():
        yield next(nxt[raw.topic])


def ros_env(tmp_path):
    """Environment for one test's ROS processes: own domain, localhost only, logs in tmp_path."""
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(random.randint(1, 100)), ROS_LOG_DIR=str(tmp_path / 'roslog'),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    return env


def cli(*args, env=None, timeout=120):
    """`bearing-twin ARGS` in a subprocess: (returncode, stdout, stderr)."""
    r = subprocess.run([str(BIN / 'bearing-twin'), *map(str, args)], capture_output=True, text=True,
                       env=env, timeout=timeout)
    return r.returncode, r.stdout, r.stderr


def start(executable, *args, env, log):
    """Start one of the package's executables (recorder, player, ...) with stderr to ``log``."""
    f = open(log, 'w')
    return subprocess.Popen([str(BIN / executable), *map(str, args)], stdout=f, stderr=subprocess.STDOUT,
                            env=env)


def wait_for_text(path, text, proc=None, timeout=20.0):
    """Wait until ``text`` appears in the log file ``path`` (a process's own report, not a sleep)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if text in Path(path).read_text(errors='replace'):
            return True
        if proc is not None and proc.poll() is not None:
            break
        time.sleep(0.02)
    raise AssertionError(f'{text!r} not in {path} after {timeout} s:\n'
                         + Path(path).read_text(errors='replace'))


def finish(proc, timeout=30.0):
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise


def clean_shm():
    """Remove the Fast DDS shared-memory segments a SIGKILLed process left (only unused ones)."""
    tool = BIN / 'fastdds'
    if tool.exists():
        subprocess.run([str(tool), 'shm', 'clean'], capture_output=True, timeout=60)
