"""Reading MCAP bags: topics, QoS and raw messages; recovery of a file whose writer was killed.

Every bag is first checked whole by bearing_twin.bags.integrity (chunk CRCs, decompression, lengths,
summary). A finished bag that passes is read through its summary (indexed, in log-time order); one
that fails is refused with one line (file, byte offset, what failed). A bag without a footer (the
writer was SIGKILLed or the disk filled) is refused with one line saying how much is recoverable.
With ``recover=True`` both are read from their valid chunks only, in file order, and ``Bag.recovery``
says what was lost (the chunks dropped, their messages and time ranges; bytes after the last
complete record).
"""
from dataclasses import dataclass, field
import struct
from pathlib import Path

from mcap.exceptions import McapError
from mcap.reader import make_reader

from bearing_twin.bags import qos as qos_yaml
from bearing_twin.bags.integrity import scan
from bearing_twin.errors import UserError

MAGIC = b'\x89MCAP0\r\n'


@dataclass
class TopicInfo:
    name: str
    type: str
    qos_profiles: list
    type_hash: str
    message_count: int = 0


@dataclass
class RawMessage:
    topic: str
    data: bytes
    log_time_ns: int
    publish_time_ns: int


@dataclass
class Recovery:
    file_bytes: int
    kept_bytes: int
    complete_chunks: int
    messages: int
    dropped: list = field(default_factory=list)   # (byte offset, what failed, start s, end s) per chunk
    dropped_messages: int | None = None           # None where the summary cannot tell
    truncated: bool = True                        # no footer: the writer did not finish
    other: list = field(default_factory=list)     # (byte offset, what) damage outside the dropped chunks

    @property
    def lost_bytes(self) -> int:
        return self.file_bytes - self.kept_bytes

    def describe(self, span_s: float) -> str:
        text = f'{self.messages} messages ({span_s:.2f} s) in {self.complete_chunks} complete chunks'
        if self.dropped:
            n = 'an unknown number of' if self.dropped_messages is None else str(self.dropped_messages)
            ranges = ', '.join(f'byte {o} ({what}; {t0:.3f}-{t1:.3f} s)' for o, what, t0, t1 in self.dropped)
            text += f'; dropped {n} messages in {len(self.dropped)} failing chunks: {ranges}'
        if self.other:
            text += '; also damaged: ' + ', '.join(f'byte {o} ({what})' for o, what in self.other[:3])
        if self.truncated or self.lost_bytes:
            text += (f'; the last {self.lost_bytes} of {self.file_bytes} bytes (the chunk being written when '
                     'the recording stopped, or what follows damage) are lost')
        return text


@dataclass
class Bag:
    path: Path
    topics: dict                     # absolute topic name -> TopicInfo
    start_ns: int
    end_ns: int
    message_count: int
    recovery: Recovery | None = None
    _messages: list = field(default=None, repr=False)   # recovered messages (recover mode only)
    recovered_metadata: dict = None   # recover mode: name -> string map of the readable metadata records

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) / 1e9 if self.message_count else 0.0

    def messages(self, topics=None, start_ns=None):
        """RawMessage in log-time order, optionally only some topics and from start_ns on."""
        wanted = None if topics is None else set(topics)
        if self._messages is not None:
            for m in self._messages:
                if (wanted is None or m.topic in wanted) and (start_ns is None or m.log_time_ns >= start_ns):
                    yield m
            return
        with open(self.path, 'rb') as f:
            reader = make_reader(f, validate_crcs=True)
            try:
                for _schema, channel, msg in reader.iter_messages(
                        topics=None if wanted is None else sorted(wanted), start_time=start_ns,
                        log_time_order=True):
                    yield RawMessage(channel.topic, msg.data, msg.log_time, msg.publish_time)
            except (McapError, struct.error, ValueError, EOFError) as exc:
                raise UserError(f'{self.path}: corrupt MCAP data ({exc})') from None

    def find_topic(self, relative_name: str) -> str:
        """The recorded topic whose name is ``relative_name`` in some namespace ('/ns/bearing/vibration')."""
        hits = [t for t in self.topics
                if t == relative_name or t == '/' + relative_name.lstrip('/')
                or t.endswith('/' + relative_name.lstrip('/'))]
        if not hits:
            raise UserError(f'{self.path}: no topic {relative_name!r} in the bag (topics: '
                            + (', '.join(sorted(self.topics)) or 'none') + ')')
        if len(hits) > 1:
            raise UserError(f'{self.path}: several topics match {relative_name!r}: {", ".join(sorted(hits))}')
        return hits[0]


def _check_file(path: Path) -> int:
    if not path.exists():
        raise UserError(f'{path}: no such file')
    if path.is_dir():
        raise UserError(f'{path}: is a directory, expected an .mcap bag')
    size = path.stat().st_size
    if size == 0:
        raise UserError(f'{path}: empty file, not an MCAP bag')
    with open(path, 'rb') as f:
        head = f.read(len(MAGIC))
    if head != MAGIC:
        raise UserError(f'{path}: not an MCAP bag (the file does not start with the MCAP magic bytes)')
    return size


def _topic_info(channel, schema) -> TopicInfo:
    md = dict(channel.metadata or {})
    try:
        profiles = qos_yaml.profiles_from_yaml(md.get('offered_qos_profiles', ''))
    except UserError:
        profiles = []
    return TopicInfo(channel.topic, schema.name if schema else '', profiles, md.get('topic_type_hash', ''))


def open_bag(path, recover=False) -> Bag:
    """A Bag for ``path``; bad or foreign files raise UserError with one line."""
    path = Path(path)
    size = _check_file(path)
    with open(path, 'rb') as f:
        f.seek(max(0, size - len(MAGIC)))
        finished = size >= 2 * len(MAGIC) and f.read() == MAGIC
    if not finished:
        bag = _recover(path, size)
        if not recover:
            span = bag.duration_s
            raise UserError(f'{path}: truncated MCAP bag (its writer did not finish: no footer); '
                            f'recoverable: {bag.recovery.describe(span)}')
        return bag
    checked = scan(path)
    if checked.problems:
        if not recover:
            raise UserError(f'{path}: corrupt MCAP bag, {checked.first_problem()}; '
                            'with --recover, analyze, view and the player read its valid chunks only')
        return _recover(path, size)
    try:
        with open(path, 'rb') as f:
            reader = make_reader(f)
            summary = reader.get_summary()
    except (McapError, struct.error, ValueError, EOFError) as exc:
        raise UserError(f'{path}: corrupt MCAP bag ({exc})') from None
    if summary is None or summary.statistics is None:
        raise UserError(f'{path}: MCAP file without a summary/statistics record (not a rosbag2-style bag)')
    stats = summary.statistics
    topics = {}
    for cid, ch in summary.channels.items():
        info = _topic_info(ch, summary.schemas.get(ch.schema_id))
        info.message_count = int(stats.channel_message_counts.get(cid, 0))
        topics[ch.topic] = info
    return Bag(path, topics, int(stats.message_start_time), int(stats.message_end_time),
               int(stats.message_count))


def _recover(path: Path, size: int) -> Bag:
    """The messages of every valid chunk in file order, and what was dropped."""
    sc = scan(path, keep=True)
    topics, kept_msgs = {}, []
    for m, _chunk in sc.messages:
        ch = sc.channels[m.channel_id]
        if ch.topic not in topics:
            topics[ch.topic] = _topic_info(ch, sc.schemas.get(ch.schema_id))
        topics[ch.topic].message_count += 1
        kept_msgs.append(RawMessage(ch.topic, m.data, m.log_time, m.publish_time))
    kept_msgs.sort(key=lambda m: m.log_time_ns)
    start = kept_msgs[0].log_time_ns if kept_msgs else 0
    end_ns = kept_msgs[-1].log_time_ns if kept_msgs else 0
    stats = sc.statistics if sc.summary_valid else None
    t0 = stats.message_start_time if stats is not None else start
    dropped = []
    for c in sc.chunks:
        if c.problem is None:
            continue
        if stats is not None and stats.message_start_time <= c.start_ns <= c.end_ns <= stats.message_end_time:
            lo, hi = c.start_ns, c.end_ns
        else:   # the chunk's own header is not trusted: the kept messages either side bound the loss
            before = [m.log_time for m, o in sc.messages if o < c.offset]
            after = [m.log_time for m, o in sc.messages if o > c.offset]
            lo, hi = (max(before) if before else t0), (min(after) if after else end_ns)
        dropped.append((c.offset, c.problem.split(' (')[0], (lo - t0) / 1e9, (hi - t0) / 1e9))
    lost = stats.message_count - len(kept_msgs) if stats is not None else None
    kept_bytes = size if sc.finished else sc.kept_bytes
    failed = {c.offset for c in sc.chunks if c.problem is not None}
    # a failing chunk fails the data-section CRC too: that one says nothing more
    other = [(o, what) for o, what in sc.problems
             if o not in failed and not (failed and what.startswith('data section CRC'))]
    rec = Recovery(size, kept_bytes, sc.valid_chunks, len(kept_msgs), dropped, lost, not sc.finished, other)
    return Bag(path, topics, start, end_ns, len(kept_msgs), rec, kept_msgs, sc.metadata)


def bag_metadata(path, name) -> dict:
    """The string map of the metadata record ``name`` in a finished bag ({} where there is none)."""
    with open(path, 'rb') as f:
        for m in make_reader(f).iter_metadata():
            if m.name == name:
                return dict(m.metadata)
    return {}


def deserialize(bag: Bag, raw: RawMessage):
    """The rclpy message of one raw message (needs rclpy and the message package)."""
    from rclpy.serialization import deserialize_message
    from bearing_twin.wire.topics import msg_class
    try:
        return deserialize_message(raw.data, msg_class(bag.topics[raw.topic].type))
    except Exception as exc:  # rclpy raises RuntimeError/TypeError/ValueError for malformed CDR
        raise UserError(f'{bag.path}: a {raw.topic} message at {raw.log_time_ns} ns does not decode as '
                        f'{bag.topics[raw.topic].type} ({type(exc).__name__})') from None

