"""`colcon build` of the package gives the executables `ros2 run bearing_twin <name>` starts, and they run.

The package source is copied into a temporary workspace (colcon and setuptools write build files next to
it), built there, and install/bearing_twin/lib/bearing_twin/{twin_node,analysis_node} are started after
sourcing install/setup.sh, as on a ROS system.
"""
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from ros_helpers import diag_values, statuses

pytestmark = [pytest.mark.ros, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[1]
SOURCES = ('setup.py', 'setup.cfg', 'package.xml', 'resource', 'bearing_twin', 'msg_config')


def colcon():
    exe = Path(sys.executable).with_name('colcon')
    return str(exe) if exe.is_file() else shutil.which('colcon')


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    if not colcon():
        pytest.skip('colcon is not installed (pip install colcon-common-extensions)')
    ws = tmp_path_factory.mktemp('colcon_ws')
    src = ws / 'src' / 'bearing_twin'
    src.mkdir(parents=True)
    for name in SOURCES:
        p = REPO / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns('__pycache__', '*.egg-info'))
        else:
            shutil.copy2(p, src / name)
    res = subprocess.run([colcon(), 'build', '--event-handlers', 'console_direct-'], cwd=ws,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return ws


def test_colcon_install_layout(workspace):
    lib = workspace / 'install' / 'bearing_twin' / 'lib' / 'bearing_twin'
    for exe in ('twin_node', 'analysis_node'):
        assert (lib / exe).is_file(), exe
    share = workspace / 'install' / 'bearing_twin' / 'share' / 'bearing_twin'
    for f in ('package.xml', 'msg_config/topics.yaml', 'msg_config/twin_node.yaml',
              'msg_config/analysis_node.yaml', 'msg_config/scenarios/healthy.yaml'):
        assert (share / f).is_file(), f
    assert (workspace / 'install' / 'share' / 'ament_index' / 'resource_index' / 'packages' /
            'bearing_twin').exists() or (workspace / 'install' / 'bearing_twin' / 'share' / 'ament_index' /
                                        'resource_index' / 'packages' / 'bearing_twin').exists()


def test_sourcing_the_install_puts_the_built_package_first(workspace):
    res = subprocess.run(['sh', '-c', '. install/setup.sh && exec "$0" -c "import bearing_twin; '
                          'print(bearing_twin.__file__)"', sys.executable], cwd=workspace,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert str(workspace / 'install') in res.stdout, res.stdout


def test_colcon_built_executables_start_and_publish(workspace, tmp_path, ros_world):
    w = ros_world
    procs = []
    try:
        vib = w.collect('vibration')
        diag = w.collect('diagnostics')
        for exe, params in (('twin_node', ['-p', 'scenario:=healthy']),
                            ('analysis_node', ['--params-file',
                                               'install/bearing_twin/share/bearing_twin/msg_config/'
                                               'analysis_node.yaml'])):
            cmd = '. install/setup.sh && exec install/bearing_twin/lib/bearing_twin/' + exe + \
                  ' --ros-args ' + ' '.join(params)
            procs.append(subprocess.Popen(['sh', '-c', cmd], cwd=workspace, env=w.env,
                                          stdout=open(tmp_path / f'{exe}.log', 'w'),
                                          stderr=subprocess.STDOUT, start_new_session=True))
        w.wait(lambda: vib and any('verdict' in diag_values(s) for s in statuses(diag, '/bearing')), 60.0,
               'vibration and a verdict from the installed executables')
        assert 'samples per chunk' in (tmp_path / 'twin_node.log').read_text()
        for p in procs:
            p.send_signal(signal.SIGINT)
        assert [p.wait(timeout=20) for p in procs] == [0, 0]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
