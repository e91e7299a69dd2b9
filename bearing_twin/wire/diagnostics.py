"""/diagnostics statuses as the nodes publish them: values encoded to text one way, decoded to a dict.

A DiagnosticStatus carries its values as key/value strings. Encoding: floats with 6 significant digits,
booleans as 'true'/'false', lists as JSON, None as ''; everything else by str().
"""
import json

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from bearing_twin.wire.messages import ns_to_stamp


def value_text(v) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return f'{v:.6g}'
    if isinstance(v, (list, tuple)):
        return json.dumps(v)
    if v is None:
        return ''
    return str(v)


def diagnostic_array(stamp_ns, level, name, message, hardware_id, values: dict) -> DiagnosticArray:
    """One status (its values encoded by value_text) in an array stamped stamp_ns."""
    status = DiagnosticStatus(level=level, name=name, message=message, hardware_id=hardware_id,
                              values=[KeyValue(key=k, value=value_text(v)) for k, v in values.items()])
    array = DiagnosticArray(status=[status])
    array.header.stamp = ns_to_stamp(stamp_ns)
    return array


def values_of(status) -> dict:
    """{key: value text} of a DiagnosticStatus, from rclpy or decoded by mcap_ros2."""
    return {str(kv.key): str(kv.value) for kv in status.values}
