"""`bearing-twin view` and the demo's .rrd: a bag (the twin's or an imported recording) as a rerun recording.

One pass over the bag in log-time order feeds the same TwinLogger as the live bridge. Verdicts and
envelope spectra recorded in the bag (an analysis node was running) are shown as recorded; a bag without
verdicts is analysed here on the analysis node's schedule (bag_analysis), so both kinds of bag give the
same screen.
"""
import hashlib
import math
import time
import uuid
from pathlib import Path

import numpy as np

from bearing_twin.bags.reader import deserialize, open_bag
from bearing_twin.bags.vibration import vibration_axis
from bearing_twin.errors import UserError
from bearing_twin.wire.messages import pointcloud_arrays, stamp_to_ns
from bearing_twin.wire.topics import TOPICS
from bearing_twin.viz.bag_analysis import analyse_blocks
from bearing_twin.viz.logger import TwinLogger
from bearing_twin.viz.markers import DEFAULT_BEARING, geometry
from bearing_twin.viz.rates import Rates
from bearing_twin.viz.sinks import check_rrd_path, open_recording
from bearing_twin.viz.verdicts import belongs, status_of

IMPORTED_BEARING = '6205'   # an imported recording without a stated bearing: the CWRU drive end
BAG_BATCH_S = 1.0           # offline nothing waits for the picture: fewer, larger columns


def _topic(bag, key, namespace, required=False):
    rel = TOPICS[key].name
    if rel.startswith('/'):
        name = rel
    elif namespace is not None:
        name = f'{namespace.rstrip("/")}/{rel}'
    else:
        try:
            return bag.find_topic(rel)
        except UserError as exc:
            if 'several topics' in str(exc):
                raise UserError(f'{exc}; choose one with --namespace') from None
            if required:
                raise
            return None
    if name in bag.topics:
        return name
    if required:
        raise UserError(f'{bag.path}: no topic {name} in the bag (topics: {", ".join(sorted(bag.topics))})')
    return None


def _metadata(path):
    from mcap.reader import make_reader
    out = {}
    with open(path, 'rb') as f:
        for m in make_reader(f).iter_metadata():
            out[m.name] = dict(m.metadata)
    return out


def _recorded_bearing(meta):
    """The designation a twin bag names in its metadata, if it is one of the parameter sets."""
    name = meta.get('bearing_twin_twin', {}).get('bearing_name')
    try:
        return geometry(name) and name if name else None
    except UserError:
        return None


def _recording_id(path: Path) -> str:
    st = path.stat()
    key = f'{path.resolve()}:{st.st_size}:{st.st_mtime_ns}'
    return str(uuid.UUID(hashlib.sha1(key.encode()).hexdigest()[:32]))


def record_bag(bag_path, rrd_path=None, *, spawn=False, bearing=None, namespace=None, channel=None,
               rpm=None, n_harmonics=3, rates=Rates(), recover=False) -> dict:
    """Write the rerun recording of ``bag_path`` to ``rrd_path`` (or a spawned viewer); a summary dict.

    ``bearing``: designation for the fault-frequency markers and the analysis; default: the one the
    bag's verdicts name, else 6203_paper for a twin bag and 6205 for an imported recording.
    ``rpm``: shaft speed for the analysis of a bag without motor/speed (ignored where the bag has it).
    ``rates``: what is kept at the full rate and what only decimated (bearing_twin.viz.rates).
    ``recover``: read a damaged or truncated bag from its valid chunks (bags.reader); noted in the summary.
    """
    if rpm is not None and not (isinstance(rpm, (int, float)) and 0 < rpm < 1e6):
        raise UserError(f'--rpm {rpm}: must be a positive shaft speed in rpm')
    t0 = time.perf_counter()
    bag_path = Path(bag_path)
    if rrd_path is not None:
        check_rrd_path(rrd_path)
    bag = open_bag(bag_path, recover=recover)
    topics = _bag_topics(bag, namespace)
    vib = topics['vibration']
    meta = _metadata(bag_path) if bag.recovery is None else bag.recovered_metadata
    if bearing is not None:
        geometry(bearing)           # an unknown designation fails before anything is written
    ns = namespace if namespace is not None else vib[:-len('/' + TOPICS['vibration'].name)]

    rec = open_recording(save=str(rrd_path) if rrd_path else None, spawn=spawn,
                         recording_id=_recording_id(bag_path), name=bag_path.name)
    log = TwinLogger(rec, batch_s=BAG_BATCH_S, n_harmonics=n_harmonics, rates=rates)
    replay = _Replay(bag, topics, log, ns, channel)
    replay.run()
    log.flush(final=True)
    if bearing is None:
        bearing = replay.verdict_bearing or _recorded_bearing(meta) or (
            IMPORTED_BEARING if 'bearing_twin_import' in meta else DEFAULT_BEARING)
    analysed = not log.verdicts
    notes = _log_verdicts_and_spectra(log, replay, geometry(bearing), bearing, analysed, rpm)
    rec.flush()
    rec.disconnect()
    blocks = replay.blocks
    return {'bag': str(bag_path), 'rrd': str(rrd_path) if rrd_path else None, 'bearing': bearing,
            'namespace': ns, 'duration_s': sum(len(b[2]) / b[1] for b in blocks), 'rows': dict(log.rows),
            'spectra': log.spectra, 'rates_hz': dict(log.rates_hz),
            'verdicts': log.verdicts, 'verdicts_from': 'analysis of the bag' if analysed else 'the bag',
            'analysis_channel': replay.field, 'notes': notes, 'seconds': time.perf_counter() - t0}


def _bag_topics(bag, namespace) -> dict:
    """{topic key: recorded name} of the topics shown; the vibration is required and must be a cloud."""
    vib = _topic(bag, 'vibration', namespace, required=True)
    if bag.topics[vib].type != TOPICS['vibration'].type:
        raise UserError(f'{bag.path}: topic {vib} has type {bag.topics[vib].type}, expected '
                        f'{TOPICS["vibration"].type}')
    topics = {'vibration': vib}
    for key in ('signals', 'speed', 'envelope_spectrum', 'diagnostics'):
        name = _topic(bag, key, namespace)
        if name is not None:
            topics[key] = name
    return topics


class _Replay:
    """One pass over the bag in log-time order: everything to the logger, and what the analysis needs
    afterwards kept (vibration blocks, speeds, recorded spectra, the shaft speed of each verdict)."""

    def __init__(self, bag, topics, log, ns, channel):
        self.bag, self.topics, self.log, self.ns, self.channel = bag, topics, log, ns, channel
        self.blocks, self.speeds, self.spectra, self.field = [], [], [], None
        self.verdict_bearing, self.last_shaft = None, {}

    def run(self):
        by_topic = {v: k for k, v in self.topics.items()}
        handlers = {'vibration': self._vibration, 'signals': self._signals, 'speed': self._speed,
                    'envelope_spectrum': self._spectrum, 'diagnostics': self._diagnostics}
        for raw in self.bag.messages(topics=list(self.topics.values())):
            handlers[by_topic[raw.topic]](deserialize(self.bag, raw))

    def _vibration(self, msg):
        stamp, cols = pointcloud_arrays(msg)
        if 't_offset' not in cols:
            raise UserError(f'{self.bag.path}: {self.topics["vibration"]} messages have no t_offset field '
                            f'(fields: {", ".join(cols)}); the samples cannot be placed in time')
        self.log.vibration(stamp, cols)
        self.field = self.field or vibration_axis(self.bag.path, cols, self.channel)
        t_off = cols['t_offset']
        if self.field in cols and t_off.size >= 2:
            with np.errstate(all='ignore'):
                rate = (t_off.size - 1) / np.float64(t_off[-1] - t_off[0])
            self.blocks.append((stamp, rate, cols[self.field], t_off))

    def _signals(self, msg):
        self.log.signals(*pointcloud_arrays(msg))

    def _speed(self, msg):
        stamp = stamp_to_ns(msg.header.stamp)
        self.speeds.append((stamp, float(msg.twist.angular.z)))
        if 'signals' not in self.topics:      # as the bridge: the chunk means only where no signals are
            self.log.speed_mean(stamp, msg.twist.angular.z)

    def _spectrum(self, msg):
        stamp, cols = pointcloud_arrays(msg)
        self.spectra.append((stamp, cols['frequency'], cols['amplitude']))

    def _diagnostics(self, msg):
        stamp = stamp_to_ns(msg.header.stamp)
        for st in map(status_of, msg.status):
            # the analysis' verdicts and the twin's health; not the bridge's or other nodes' statuses
            if st.kind not in ('bearing', 'twin') or not belongs(st, self.ns):
                continue
            self.log.status(stamp, st)
            if st.kind == 'bearing' and st.number('shaft_hz'):
                end = st.values.get('window_end_ns', '')
                self.last_shaft[int(end) if end.isdigit() else stamp] = st.number('shaft_hz')
                self.verdict_bearing = self.verdict_bearing or st.values.get('bearing') or None


def _log_verdicts_and_spectra(log, replay, geom, bearing, analysed, rpm) -> list:
    """The bag's own spectra, or (a bag without verdicts) the analysis of its vibration; the notes."""
    blocks, speeds = replay.blocks, replay.speeds
    bag = replay.bag
    notes = [f'recovered: {bag.recovery.describe(bag.duration_s)}'] if bag.recovery is not None else []
    if analysed and blocks and not speeds:
        if rpm is not None:
            speeds = [(blocks[0][0], rpm * 2 * math.pi / 60)]
        else:
            notes.append(f'no {TOPICS["speed"].name} in the bag: no analysis (give --rpm)')
    if not blocks:
        notes.append(f'no vibration samples on {replay.topics["vibration"]}')
    if analysed and blocks and speeds:
        for r in analyse_blocks(blocks, speeds, geom, bearing, status_name=f'{replay.ns}/bearing'):
            log.status(r.stamp_ns, r.status)
            if r.spectrum is not None:
                log.spectrum(r.stamp_ns, r.spectrum[0], r.spectrum[1], geom, r.shaft_hz)
    else:
        last_shaft = replay.last_shaft
        for stamp, freq, amp in replay.spectra:
            # the verdict of the same window carries its shaft speed (same stamp), else the one before
            earlier = [s for s in last_shaft if s <= stamp] or sorted(last_shaft)[:1]
            shaft = last_shaft[max(earlier)] if earlier else None
            log.spectrum(stamp, freq, amp, geom, shaft)
    return notes
