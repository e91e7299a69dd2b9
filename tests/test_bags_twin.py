"""Simulate -> bag -> analyze, and compare a twin bag against the twin itself."""
import math
from pathlib import Path

import numpy as np
import pytest

from bag_helpers import check_rosbag2, cli
from bearing_twin.analysis.detector import diagnose
from bearing_twin.io.recordings import load_signal
from bearing_twin.bags.reader import open_bag
from bearing_twin.bags.vibration import read_vibration
from bearing_twin.bags.twin_bag import write_twin_bag
from bearing_twin.model.config import load_config
from bearing_twin.model.twin import Twin
from bearing_twin.wire.topics import TOPICS

pytest.importorskip('rclpy')
DURATION_S = 2.0


@pytest.fixture(scope='module')
def twin_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('twin') / 'default.mcap'
    steps = []
    res = write_twin_bag(Twin(load_config(scenario='default')), DURATION_S, path, progress=steps.append)
    assert sum(steps) == pytest.approx(DURATION_S)
    return path, res


def test_twin_bag_holds_the_node_topics_and_passes_the_checker(twin_bag):
    path, res = twin_bag
    check_rosbag2(path)
    bag = open_bag(path)
    assert set(bag.topics) == {'/' + TOPICS[k].name for k in
                               ('vibration', 'speed', 'torque', 'friction_torque', 'signals')}
    assert all(t.message_count == round(DURATION_S / 0.02) for t in bag.topics.values())
    assert res['accel_y'].size == DURATION_S * 50000
    assert bag.topics['/bearing/vibration'].qos_profiles[0]['depth'] == TOPICS['vibration'].qos['depth']


def test_round_trip_signal_equals_the_twin_output(twin_bag):
    path, _ = twin_bag
    twin = Twin(load_config(scenario='default'))
    out = twin.advance(int(DURATION_S * twin.sample_rate_hz))
    np.testing.assert_array_equal(out['accel_y'], twin_bag[1]['accel_y'])   # chunking changes nothing
    rec = read_vibration(path)
    assert rec.fs_hz == twin.sample_rate_hz
    assert rec.source['gaps'] == 0 and rec.source['channel'] == 'accel_y'
    # float32 on the wire: equal to the model's float64 output within float32 rounding
    np.testing.assert_allclose(rec.signal, out['accel_y'], rtol=1e-6,
                               atol=1e-6 * np.abs(out['accel_y']).max())
    assert rec.shaft_hz == pytest.approx(np.mean(out['speed']) / (2 * math.pi), rel=1e-3)
    # the analysis loader dispatches .mcap here, and the verdict is that of the raw arrays
    loaded = load_signal(path)
    a = diagnose(loaded.signal, loaded.fs_hz, loaded.shaft_hz, twin.geometry)
    b = diagnose(out['accel_y'], twin.sample_rate_hz, np.mean(out['speed']) / (2 * math.pi), twin.geometry)
    assert a.verdict == b.verdict == 'outer_race'


@pytest.mark.slow
def test_analyze_cli_reads_a_bag(twin_bag):
    path, _ = twin_bag
    code, out, err = cli('analyze', path)            # the bag names the bearing it simulated
    assert code == 0, err
    assert 'verdict: outer_race' in out and 'bearing 6203_paper' in out


@pytest.mark.slow
def test_compare_twin_bag_against_itself_is_identical(twin_bag, tmp_path):
    path, _ = twin_bag
    code, out, err = cli('compare', path, '--twin', 'default', '--out', tmp_path / 'rep', '--json')
    assert code == 0, err
    import json
    res = json.loads(out)
    r, t = res['recorded'], res['twin']
    assert r['verdict'] == t['verdict'] == 'outer_race'
    assert res['envelope_spectrum_similarity'] > 0.999
    assert res['line_frequency_difference_percent']['outer_race'] < 0.01
    for k in ('rms_m_s2', 'kurtosis', 'crest_factor'):
        assert t[k] == pytest.approx(r[k], rel=1e-4)
    for f in ('report.md', 'compare.json', 'signals.png', 'envelope_spectra.png'):
        assert (tmp_path / 'rep' / f).stat().st_size > 100


@pytest.mark.slow
def test_bag_without_vibration_is_refused(tmp_path):
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float64
    from bearing_twin.bags.writer import BagWriter
    p = tmp_path / 'other.mcap'
    with BagWriter(p) as w:
        w.add_topic('/x', 'std_msgs/msg/Float64')
        w.write('/x', serialize_message(Float64(data=1.0)), 1)
    out_dir = tmp_path / 'rep'
    code, out, err = cli('compare', p, '--twin', 'default', '--out', out_dir)
    assert code == 2 and err.count('\n') == 1 and "no topic 'bearing/vibration'" in err
    assert 'Traceback' not in err and not out_dir.exists()


@pytest.mark.parametrize('name, verdict', [('healthy_1500rpm.mcap', 'healthy'),
                                           ('outer_race_1mm_1500rpm.mcap', 'outer_race')])
def test_sample_bags(name, verdict):
    from bearing_twin.model.bearing_geometry import BearingGeometry
    path = Path(__file__).resolve().parents[1] / 'bags' / name
    check_rosbag2(path)
    rec = read_vibration(path)
    geometry = BearingGeometry(**rec.source['bearing'])   # the twin bag names its bearing
    assert geometry.name == '6203_paper'
    d = diagnose(rec.signal, rec.fs_hz, rec.shaft_hz, geometry)
    assert d.verdict == verdict


def test_same_seed_same_bytes(tmp_path):
    paths = [tmp_path / 'a.mcap', tmp_path / 'b.mcap']
    for p in paths:
        write_twin_bag(Twin(load_config(scenario='default')), 0.2, p)
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_bad_duration_writes_nothing(tmp_path):
    from bearing_twin.errors import UserError
    p = tmp_path / 'x.mcap'
    with pytest.raises(UserError, match='positive'):
        write_twin_bag(Twin(load_config(scenario='default')), -1, p)
    assert not p.exists()
