"""The one /diagnostics encoder of the nodes, and its decoder."""
from diagnostic_msgs.msg import DiagnosticStatus

from bearing_twin.wire.diagnostics import diagnostic_array, value_text, values_of


def test_values_are_encoded_one_way():
    assert [value_text(v) for v in (True, False, 0.1234567, 3, None, [1, 2], 'x')] == \
        ['true', 'false', '0.123457', '3', '', '[1, 2]', 'x']


def test_an_array_round_trips_through_the_decoder():
    arr = diagnostic_array(1_500_000_123, DiagnosticStatus.ERROR, '/ns/bearing', 'outer_race', '6205',
                           {'verdict': 'outer_race', 'confidence': 0.9, 'ok': True})
    (status,) = arr.status
    assert (arr.header.stamp.sec, arr.header.stamp.nanosec) == (1, 500_000_123)
    assert status.name == '/ns/bearing' and status.hardware_id == '6205'
    assert status.level == DiagnosticStatus.ERROR
    assert values_of(status) == {'verdict': 'outer_race', 'confidence': '0.9', 'ok': 'true'}
