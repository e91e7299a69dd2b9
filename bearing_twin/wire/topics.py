"""The one table of topic names, message types and QoS (msg_config/topics.yaml), as Python objects."""
from dataclasses import dataclass
import importlib

from bearing_twin.errors import UserError
from bearing_twin.resources import config_dir, load_yaml


@dataclass(frozen=True)
class Topic:
    key: str
    name: str   # relative names follow the node's namespace; '/clock', '/diagnostics' are global
    type: str   # 'sensor_msgs/msg/PointCloud2'
    qos: dict
    content: str = ''


def _load() -> dict:
    table = load_yaml(config_dir() / 'topics.yaml').get('topics', {})
    return {key: Topic(key=key, name=t['name'], type=t['type'], qos=dict(t.get('qos', {})),
                       content=str(t.get('content', '')))
            for key, t in table.items()}


TOPICS = _load()


def msg_class(type_name: str):
    """'sensor_msgs/msg/PointCloud2' -> the rclpy message class."""
    parts = type_name.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise UserError(f'message type {type_name!r}: expected pkg/msg/Type')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError):
        raise UserError(f'message type {type_name!r} is not installed') from None


def qos_profile(key: str):
    """The rclpy QoSProfile of topic ``key`` as the table gives it."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    q = TOPICS[key].qos
    return QoSProfile(
        depth=int(q.get('depth', 10)),
        history=HistoryPolicy.KEEP_LAST,
        reliability={'reliable': ReliabilityPolicy.RELIABLE,
                     'best_effort': ReliabilityPolicy.BEST_EFFORT}[q.get('reliability', 'reliable')],
        durability={'volatile': DurabilityPolicy.VOLATILE,
                    'transient_local': DurabilityPolicy.TRANSIENT_LOCAL}[q.get('durability', 'volatile')])
