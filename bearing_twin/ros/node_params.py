"""ROS parameters of the two nodes and their mapping onto the model configuration.

The model configuration (scenario, file, dotted overrides, seed) is read once at start-up and read-only
afterwards; what may change at run time (faults, speed set-point, load) is validated by the
model itself in the node's parameter callback, so a refused value carries the model's reason.

Faults are a string array, one string per fault as ``Fault.parse`` reads it; an empty list (or ``''``)
means healthy.
"""
from dataclasses import dataclass, field, fields
import math

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.parameter import Parameter

from bearing_twin.errors import UserError

RUNTIME_TWIN_PARAMETERS = ('faults', 'speed_setpoint_rad_s', 'load_torque_n_m')


def _ro(description):
    return ParameterDescriptor(description=description, read_only=True)


def _rw(description, **kw):
    return ParameterDescriptor(description=description, **kw)


# ---------------------------------------------------------------- faults as strings

def parse_faults(value) -> list:
    """A ROS parameter value (string array, one string, or an empty array of any type) -> [Fault]."""
    if value is None or value == '' or (isinstance(value, (list, tuple)) and len(value) == 0):
        return []
    if isinstance(value, str):
        value = [value]
    if not all(isinstance(v, str) for v in value):
        raise UserError('faults: expected a list of strings such as "outer_race parabolic length_mm=1"')
    from bearing_twin.model.faults import Fault
    return [Fault.parse(v, i) for i, v in enumerate(value) if v.strip()]


def finite(name, value, lo=-math.inf, hi=math.inf):
    from bearing_twin.model.validation import check_number
    return check_number(name, value, lo, hi)


# ---------------------------------------------------------------- twin node

@dataclass
class TwinSettings:
    config: object      # bearing_twin.model.config.TwinConfig
    seed: object
    chunk_period_s: float
    realtime: bool
    publish_clock: bool
    frame_id: str
    signals_rate_hz: float
    health_period_s: float
    max_catch_up_chunks: int
    faults: list = field(default_factory=list)


def declare_twin_parameters(node) -> TwinSettings:
    """Declare every twin parameter on ``node``; return the resolved settings or raise UserError."""
    from bearing_twin.model.config import load_config

    d = node.declare_parameter
    scenario = d('scenario', 'default', _ro('scenario name in msg_config/scenarios')).value
    config_file = d('config_file', '', _ro('YAML model configuration; overrides scenario when set')).value
    overrides = d('config_overrides', Parameter.Type.STRING_ARRAY,
                  _ro('dotted key=value overrides of the model configuration, '
                      'e.g. ["operating.speed_setpoint_rpm=600"]'))
    overrides = list(overrides.value or []) if overrides.type_ != Parameter.Type.NOT_SET else []
    seed = d('seed', -1, _ro('random seed of the model (slip, sensor noise); -1: the configuration\'s')).value
    for kind in ('bearing', 'motor', 'structure', 'sensor'):
        name = d(kind, '', _ro(f'{kind} parameter set in msg_config/params; empty: the scenario\'s')).value
        if name:
            overrides.append(f'{kind}={name}')
    sample_rate = d('sample_rate_hz', 0.0, _ro('output sample rate (Hz); 0: the configuration\'s')).value
    if sample_rate:
        overrides.append(f'simulation.sample_rate_hz={float(sample_rate)!r}')
    if int(seed) >= 0:
        overrides.append(f'simulation.seed={int(seed)}')
    # the initial operating point goes into the configuration, so that the twin starts in steady state
    # there; dynamic typing: `ros2 param set ... 100` sends an integer, the callback takes any number
    for name, key, scale in (('speed_setpoint_rad_s', 'operating.speed_setpoint_rpm', 30 / math.pi),
                             ('load_torque_n_m', 'operating.load_torque_n_m', 1.0)):
        value = d(name, None, _rw(f'{name}: run-time operating point (also the cmd/ topics); not given: '
                                  f'the configuration\'s {key}', dynamic_typing=True)).value
        if value is not None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise UserError(f'{name}={value!r}: expected a number')
            overrides.append(f'{key}={finite(name, value) * scale!r}')
    cfg = load_config(path=config_file, overrides=overrides) if config_file else \
        load_config(scenario=scenario, overrides=overrides)

    s = TwinSettings(
        config=cfg,
        seed=None if int(seed) < 0 else int(seed),
        chunk_period_s=finite('chunk_period_s', d('chunk_period_s', 0.02, _ro(
            'simulated time per published chunk (s); one tick of the node')).value, 1e-3, 1.0),
        realtime=bool(d('realtime', True, _ro(
            'true: pace ticks by the wall clock; false: as fast as possible, publishing /clock')).value),
        publish_clock=bool(d('publish_clock', False, _ro(
            'publish /clock in real-time mode too (always published when realtime is false)')).value),
        frame_id=str(d('frame_id', 'bearing_housing', _ro('header.frame_id of every message')).value),
        signals_rate_hz=finite('signals_rate_hz', d('signals_rate_hz', 5000.0, _ro(
            'rate of motor/signals (Hz); the sample rate divided by an integer')).value, 1.0, 1e7),
        health_period_s=finite('health_period_s', d('health_period_s', 1.0, _ro(
            'period of the twin\'s own status on /diagnostics (s)')).value, 0.05, 60.0),
        max_catch_up_chunks=int(finite('max_catch_up_chunks', d('max_catch_up_chunks', 50, _ro(
            'chunks computed back to back when late before callbacks are serviced again')).value, 1, 10000)),
    )
    faults = d('faults', None, _rw(
        'faults, one string each: "outer_race parabolic length_mm=1 angle_deg=270"; [] healthy; '
        'default: the configuration\'s', dynamic_typing=True))
    s.faults = list(cfg.faults) if faults.type_ == Parameter.Type.NOT_SET else parse_faults(faults.value)
    return s


# ---------------------------------------------------------------- analysis node

@dataclass
class AnalysisSettings:
    bearing: str
    vibration_field: str
    shaft_speed_rad_s: float
    sample_rate_hz: float
    window_s: float
    min_window_s: float
    max_window_s: float
    hop_s: float
    status_name: str
    publish_spectrum: bool
    detector: object


def _detector_parameter_type(value):
    if isinstance(value, bool):
        return Parameter.Type.BOOL
    if isinstance(value, int):
        return Parameter.Type.INTEGER
    if isinstance(value, float):
        return Parameter.Type.DOUBLE
    if isinstance(value, str):
        return Parameter.Type.STRING
    if isinstance(value, tuple) and value and all(isinstance(v, float) for v in value):
        return Parameter.Type.DOUBLE_ARRAY
    return None


def declare_analysis_parameters(node) -> AnalysisSettings:
    """Declare the analysis parameters; every field of DetectorSettings becomes ``detector.<field>``."""
    from bearing_twin.analysis.detector import DetectorSettings
    from bearing_twin.model.bearing_geometry import bearing_by_designation

    d = node.declare_parameter
    bearing = str(d('bearing', '6203_paper', _ro(
        'bearing designation in msg_config/params/bearings.yaml (its fault frequencies)')).value)
    bearing_by_designation(bearing)  # unknown designation -> UserError naming the known ones
    s = AnalysisSettings(
        bearing=bearing,
        vibration_field=str(d('vibration_field', 'accel_y', _ro(
            'field of the vibration cloud to analyse (a single-axis recording may call it accel)')).value),
        shaft_speed_rad_s=finite('shaft_speed_rad_s', d('shaft_speed_rad_s', 0.0, _rw(
            'fixed shaft speed (rad/s); 0: the mean of motor/speed over the window')).value, 0.0, 1e4),
        sample_rate_hz=finite('sample_rate_hz', d('sample_rate_hz', 0.0, _ro(
            'sample rate of the vibration (Hz); 0: from the t_offset field')).value, 0.0, 1e7),
        window_s=finite('window_s', d('window_s', 0.0, _rw(
            'analysis window (s); 0: the shortest the current speed needs, within min/max')).value,
            0.0, 60.0),
        min_window_s=finite('min_window_s', d('min_window_s', 0.5, _ro(
            'shortest automatic window (s)')).value, 0.01, 60.0),
        max_window_s=finite('max_window_s', d('max_window_s', 4.0, _ro(
            'longest automatic window, also the buffer length (s)')).value, 0.01, 60.0),
        hop_s=finite('hop_s', d('hop_s', 0.5, _rw(
            'data time between two analyses (s)')).value, 0.01, 60.0),
        status_name=str(d('status_name', '', _ro(
            'name of the DiagnosticStatus; empty: "<namespace>/bearing"')).value),
        publish_spectrum=bool(d('publish_spectrum', True, _ro(
            'publish bearing/envelope_spectrum after every analysis')).value),
        detector=None,
    )
    if s.min_window_s > s.max_window_s:
        raise UserError(f'min_window_s={s.min_window_s} must not exceed max_window_s={s.max_window_s}')
    if s.window_s > s.max_window_s:
        raise UserError(f'window_s={s.window_s} must not exceed max_window_s={s.max_window_s}')
    values = {}
    default = DetectorSettings()
    for f in fields(DetectorSettings):
        v = getattr(default, f.name)
        ptype = _detector_parameter_type(v)
        if ptype is None:
            continue  # None: not a ROS parameter; the detector's default applies
        default_value = list(v) if isinstance(v, tuple) else v
        values[f.name] = d('detector.' + f.name, default_value, _rw(f'DetectorSettings.{f.name}')).value
    s.detector = detector_settings(values)
    return s


def detector_settings(values: dict):
    """DetectorSettings from parameter values; its own validation (if any) gives the reason."""
    from bearing_twin.analysis.detector import DetectorSettings
    # arrays arrive as lists or array.array; the settings hold tuples
    values = {k: v if isinstance(v, (bool, int, float, str)) else tuple(float(x) for x in v)
              for k, v in values.items()}
    try:
        return DetectorSettings(**values)
    except UserError:
        raise                           # already names the parameter
    except (TypeError, ValueError) as exc:
        raise UserError(f'detector: {exc}') from None

