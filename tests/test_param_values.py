"""glider_msgs_py.param_values: the typed parameter rule every node uses."""
import math

import pytest

from glider_msgs_py.param_values import coerce


@pytest.mark.parametrize('value, default, expected', [
    (3, 1.5, 3.0), (2.5, 1.5, 2.5), (True, False, True), (7, 1, 7), ('los', 'direct', 'los'),
    ([1.0, 2.0], [0.0], [1.0, 2.0]),
])
def test_values_of_the_default_type_are_taken(value, default, expected):
    out = coerce('node', 'p', value, default)
    assert out == expected and type(out) is type(expected)


@pytest.mark.parametrize('value, default, words', [
    (True, 1.0, 'must be a number'), ('2', 1.0, 'must be a number'), (math.nan, 1.0, 'must be finite'),
    (math.inf, 1.0, 'must be finite'), (1.0, 1, 'must be an integer'), (True, 1, 'must be an integer'),
    (1, False, 'must be true or false'), (3, 'los', 'must be a string'),
])
def test_wrong_kinds_are_refused_by_name(value, default, words):
    with pytest.raises(ValueError, match=f"^glider_plant: parameter 'mass.m_kg' {words}"):
        coerce('glider_plant', 'mass.m_kg', value, default)
