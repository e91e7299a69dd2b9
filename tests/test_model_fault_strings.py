"""Fault strings (the twin node's `faults` parameter, `demo --fault`): Fault.parse and str(Fault)."""
import math

import pytest

from bearing_twin.errors import UserError
from bearing_twin.model.faults import Fault


def test_parse_reads_locations_shapes_and_edge_units():
    f = Fault.parse('inner_race triangular length_mm=0.5 angle_deg=90')
    assert (f.location, f.shape) == ('inner_race', 'triangular')
    assert f.length_m == pytest.approx(0.5e-3) and f.angle_rad == pytest.approx(math.pi / 2)
    assert Fault.parse('outer_race') == Fault.from_config({})   # the defaults of a scenario entry
    assert Fault.parse('rolling_element, parabolic, element_index=2').element_index == 2


@pytest.mark.parametrize('fault', [Fault(), Fault('inner_race', 'rectangular', 0.3e-3, 1.0, depth_m=2e-5),
                                   Fault('rolling_element', 'triangular', 0.7e-3, 0.0, element_index=3)])
def test_str_is_read_back_by_parse(fault):
    back = Fault.parse(str(fault))
    assert str(back) == str(fault)
    assert back.location == fault.location and back.element_index == fault.element_index
    assert back.length_m == pytest.approx(fault.length_m, rel=1e-5)


@pytest.mark.parametrize('text, says', [('', 'empty fault string'),
                                        ('outer_race length_mm=x', 'not a number'),
                                        ('sideways', 'neither a location'),
                                        ('outer_race length_mm=200', 'length_mm')])
def test_bad_strings_raise_one_line(text, says):
    with pytest.raises(UserError, match=says):
        Fault.parse(text, 3)


def test_bad_input_is_a_value_error_for_library_callers():
    with pytest.raises(ValueError, match='neither a location'):
        Fault.parse('sideways')
