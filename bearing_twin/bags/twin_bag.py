"""`bearing-twin simulate --out FILE.mcap`: the twin's topics straight into a bag, without DDS.

The messages are exactly those the twin node publishes (bearing_twin.wire.messages.chunk_messages),
with the QoS of the topic table, so analysing or replaying this bag is the same as recording the node.
A message's log time is the simulated time at which its chunk is complete, i.e. when the node would
publish it; header stamps carry the time of the chunk's first sample.
"""
from fractions import Fraction
import math

import numpy as np

from bearing_twin.bags.writer import BagWriter
from bearing_twin.errors import UserError
from bearing_twin.wire.messages import chunk_messages
from bearing_twin.wire.topics import TOPICS

DEFAULT_CHUNK_S = 0.02   # one message per topic every 20 ms: 50 Hz, the twin node's publishing rate
# the geometry the twin ran with, so that an analysis of the bag needs no --bearing
BEARING_KEYS = ('name', 'n_elements', 'element_diameter_m', 'pitch_diameter_m', 'contact_angle_rad')
TWIN_TOPIC_KEYS = ('vibration', 'speed', 'torque', 'friction_torque', 'signals')


def absolute(name: str) -> str:
    return name if name.startswith('/') else '/' + name


def write_twin_bag(twin, duration_s, path, progress=None, chunk_s=DEFAULT_CHUNK_S, start_ns=0,
                   frame_id='bearing_housing', signals_rate_hz=5000.0) -> dict:
    """Step ``twin`` for ``duration_s`` seconds and write its messages to ``path``.

    ``progress(dt_s)`` (tqdm's ``update``) is called after each chunk with the simulated seconds it
    added. Returns the twin's signals over the run (the dict of ``Twin.advance``, concatenated), as the
    .npz path of ``simulate`` does, for its summary. On any error the partial file is removed.
    """
    try:
        duration_s = float(duration_s)
    except (TypeError, ValueError):
        raise UserError(f'duration {duration_s!r}: must be a number of seconds') from None
    if not math.isfinite(duration_s) or duration_s <= 0:
        raise UserError(f'duration {duration_s!r}: must be a positive number of seconds')
    fs = float(twin.sample_rate_hz)
    per_chunk = max(1, int(round(chunk_s * fs)))
    total = int(round(duration_s * fs))
    # as the twin node: motor/signals at signals_rate_hz, stamps from the sample index (no drift)
    decimation = max(1, int(round(fs / signals_rate_hz)))
    done = 0
    parts = []
    with BagWriter(path) as bag:
        for key in TWIN_TOPIC_KEYS:
            t = TOPICS[key]
            bag.add_topic(absolute(t.name), t.type, [t.qos])
        bag.add_metadata('bearing_twin_twin', {
            'speed_setpoint_rad_s': repr(float(twin.speed_setpoint)),
            'load_torque_n_m': repr(float(twin.load_torque)),
            'seed': str(getattr(twin, 'seed', getattr(twin, '_seed', ''))),
            'sample_rate_hz': repr(fs), 'start_time_s': repr(float(twin.time_s)),
            **{f'bearing_{k}': str(getattr(twin.geometry, k)) for k in BEARING_KEYS}})
        while done < total:
            n = min(per_chunk, total - done)
            out = twin.advance(n)
            stamp = start_ns + round(Fraction(done * 1_000_000_000) / Fraction(fs))
            log_time = start_ns + round(Fraction((done + n) * 1_000_000_000) / Fraction(fs))
            for key, msg in chunk_messages(out, stamp, frame_id=frame_id, signals_decimation=decimation):
                bag.write_message(absolute(TOPICS[key].name), msg, log_time)
            parts.append(out)
            done += n
            if progress is not None:
                progress(n / fs)
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
