"""The package's import arrows run one way: model, analysis and io load no ROS; bags and wire know no
nodes."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / 'bearing_twin'


def imported_modules(subpackage):
    """(file, module) for every import in the subpackage, module-level or inside a function."""
    for path in sorted((PACKAGE / subpackage).rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                yield from ((path.name, a.name) for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                yield path.name, node.module


def test_importing_analysis_io_and_model_loads_no_ros():
    # every submodule, in a fresh interpreter, so nothing imported by another test hides a ROS import
    modules = ['bearing_twin.analysis', 'bearing_twin.io', 'bearing_twin.model']
    code = f'''
import importlib, pkgutil, sys
for top in {modules!r}:
    pkg = importlib.import_module(top)
    for info in pkgutil.walk_packages(pkg.__path__, top + '.'):
        importlib.import_module(info.name)
ros = sorted(m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosidl_runtime_py', 'sensor_msgs',
                                                          'builtin_interfaces')
             or m.startswith(('bearing_twin.ros', 'bearing_twin.bags', 'bearing_twin.wire')))
print(','.join(ros))
'''
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '', f'{modules} loaded {out.stdout.strip()}'


@pytest.mark.parametrize('subpackage, forbidden', [
    ('analysis', ('bearing_twin.bags', 'bearing_twin.ros', 'bearing_twin.wire', 'bearing_twin.viz', 'rclpy')),
    ('model', ('bearing_twin.analysis', 'bearing_twin.bags', 'bearing_twin.ros', 'bearing_twin.io', 'rclpy')),
    ('io', ('bearing_twin.analysis', 'bearing_twin.ros', 'bearing_twin.wire', 'rclpy')),
    ('wire', ('bearing_twin.ros', 'bearing_twin.bags', 'bearing_twin.analysis')),
    ('bags', ('bearing_twin.ros',)),
])
def test_no_import_against_the_arrows(subpackage, forbidden):
    bad = [f'{f}: {m}' for f, m in imported_modules(subpackage) if m.startswith(forbidden)]
    assert not bad, bad


def test_io_hands_mcap_to_bags_only_when_one_is_read():
    # the one arrow from io to bags is the call-time import in the .mcap reader
    hits = [(f, m) for f, m in imported_modules('io') if m.startswith('bearing_twin.bags')]
    assert hits == [('recordings.py', 'bearing_twin.bags.vibration')]
