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
    """Run ../shared/tools/check_rosbag2_compat.py on a bag; fail the test with its output if it objects."""
    need_shared(CHECKER)
    r = subprocess.run([sys.executable, str(CHECKER), str(path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr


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
