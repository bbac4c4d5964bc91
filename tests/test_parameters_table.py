"""lauv_msgs_py.parameters: the one descriptor builder and declare loop of every node's table."""
from __future__ import annotations

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.faults]

TABLE = {
    "rate_hz": (50.0, "a float with a range", (1.0, 100.0), True),
    "count": (3, "an int with a range", (1, 10), False),
    "name": ("a", "a string", None, False),
    "flag": (False, "a bool", None, False),
    "poles": ([-1.0, -2.0], "a float list", None, False),
}


def _node(ctx, overrides=()):
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    return Node("param_table_test", context=ctx, start_parameter_services=False,
                parameter_overrides=[Parameter(k, value=v) for k, v in overrides])


def test_descriptor_ranges_by_default_type():
    from lauv_msgs_py.parameters import descriptor, range_text

    d = descriptor(50.0, "x", (1.0, 100.0), True)
    assert d.read_only and (d.floating_point_range[0].from_value, d.floating_point_range[0].to_value) == (1.0, 100.0)
    assert not d.integer_range
    d = descriptor(3, "x", (1, 10), False)
    assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (1, 10) and not d.floating_point_range
    assert not descriptor(True, "x", None, False).integer_range
    with pytest.raises(TypeError):
        descriptor("s", "x", (0, 1), False)
    assert range_text((1, 10)) == "[1, 10]" and range_text(None) == "none"


def test_declare_table_values_and_overrides(rclpy_context):
    from lauv_msgs_py.parameters import declare_table

    node = _node(rclpy_context, [("rate_hz", 20.0), ("count", 10)])
    try:
        v = declare_table(node, TABLE)
        assert v == {"rate_hz": 20.0, "count": 10, "name": "a", "flag": False, "poles": [-1.0, -2.0]}
        assert node.describe_parameter("rate_hz").read_only
    finally:
        node.destroy_node()


@pytest.mark.parametrize("key, value, reason", [("rate_hz", 500.0, "must be in [1.0, 100.0]"),
                                                ("count", 0, "must be in [1, 10]"),
                                                ("count", 2.5, "must be of type int"),
                                                ("flag", "yes", "must be of type bool")])
def test_bad_override_names_the_key(rclpy_context, key, value, reason):
    from lauv_msgs_py.core.errors import ParameterError
    from lauv_msgs_py.parameters import declare_table

    node = _node(rclpy_context, [(key, value)])
    try:
        with pytest.raises(ParameterError) as e:
            declare_table(node, TABLE)
        assert e.value.key == key and e.value.value == value and e.value.reason == reason
        assert str(e.value) == f"parameter '{key}' = {value!r}: {reason}"
    finally:
        node.destroy_node()
