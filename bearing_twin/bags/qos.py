"""offered_qos_profiles as rosbag2 (Jazzy, bag metadata version 9) stores it in a channel's metadata.

Without a 'rosbag2' metadata record ros2 bag reads version 9: enums are strings and durations are
{sec, nsec}. A profile here is a plain dict with those keys, so this module needs no rclpy.
"""
import yaml

from bearing_twin.errors import UserError

# rmw's "infinite" duration as rosbag2 Jazzy writes it (RMW_DURATION_INFINITE, in sec/nsec form)
INFINITE = {'sec': 9223372036, 'nsec': 854775807}
ENUMS = {
    'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
    'reliability': ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available'),
    'liveliness': ('system_default', 'automatic', 'manual_by_topic', 'unknown', 'best_available'),
}
# the rmw integer values that version <= 8 metadata holds
INT_ENUMS = {
    'history': {0: 'system_default', 1: 'keep_last', 2: 'keep_all', 3: 'unknown'},
    'reliability': {0: 'system_default', 1: 'reliable', 2: 'best_effort', 3: 'unknown', 4: 'best_available'},
    'durability': {0: 'system_default', 1: 'transient_local', 2: 'volatile', 3: 'unknown',
                   4: 'best_available'},
    'liveliness': {0: 'system_default', 1: 'automatic', 3: 'manual_by_topic', 4: 'unknown',
                   5: 'best_available'},
}


def full_profile(qos: dict) -> dict:
    """Complete profile from a partial one such as topics.yaml's {reliability, durability, depth}."""
    p = {'history': 'keep_last', 'depth': 10, 'reliability': 'reliable', 'durability': 'volatile',
         'deadline': dict(INFINITE), 'lifespan': dict(INFINITE), 'liveliness': 'automatic',
         'liveliness_lease_duration': dict(INFINITE), 'avoid_ros_namespace_conventions': False}
    for k, v in (qos or {}).items():
        if k not in p:
            raise UserError(f'QoS key {k!r}: not one of {", ".join(p)}')
        p[k] = v
    for k, allowed in ENUMS.items():
        if p[k] not in allowed:
            raise UserError(f'QoS {k}={p[k]!r}: not one of {", ".join(allowed)}')
    p['depth'] = int(p['depth'])
    for k in ('deadline', 'lifespan', 'liveliness_lease_duration'):
        if not (isinstance(p[k], dict) and {'sec', 'nsec'} <= set(p[k])):
            raise UserError(f'QoS {k}={p[k]!r}: expected {{sec, nsec}}')
        p[k] = {'sec': int(p[k]['sec']), 'nsec': int(p[k]['nsec'])}
    p['avoid_ros_namespace_conventions'] = bool(p['avoid_ros_namespace_conventions'])
    return p


def profiles_to_yaml(profiles: list) -> str:
    return yaml.safe_dump([full_profile(p) for p in profiles], sort_keys=False)


def profiles_from_yaml(text: str) -> list:
    """Profiles of a channel; integer enums (metadata version <= 8) are mapped to their names."""
    if not text:
        return []
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        raise UserError('offered_qos_profiles is not valid YAML') from None
    if not isinstance(data, list):
        raise UserError('offered_qos_profiles is not a list of profiles')
    out = []
    for p in data:
        p = dict(p)
        for k, names in INT_ENUMS.items():
            if isinstance(p.get(k), int) and not isinstance(p[k], bool) and p[k] in names:
                p[k] = names[p[k]]
        out.append(full_profile({k: v for k, v in p.items() if k in full_profile({})}))
    return out
