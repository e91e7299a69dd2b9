"""Reading a vibration recording from a file: .mat (CWRU's variables, other rigs' structs), CSV and other
text tables, WAV, .npz from `bearing-twin simulate`, .mcap.

Every loader returns a :class:`Recording` with the acceleration in m/s^2, the sampling rate, the shaft
frequency where the file carries one, and where it came from. Bad input raises UserError with one line.
"""
from dataclasses import dataclass, field
from pathlib import Path
import wave
import json
import zipfile

import numpy as np
import scipy.io

from bearing_twin.io.mat_bounds import check_mat
from bearing_twin.io.npz_bounds import check_npz
from bearing_twin.io.text_table import read_text_table
from bearing_twin.errors import UserError

G_M_S2 = 9.80665  # standard gravity: CWRU accelerometers are in g
CWRU_RATES_HZ = (12000.0, 48000.0)  # the only rates the CWRU Bearing Data Center publishes
NPZ_DEFAULT_CHANNEL = 'accel_y'
# a scalar of one of these names beside a .mat channel is its sampling rate (MFPT: bearing.sr)
MAT_RATE_NAMES = ('sr', 'fs', 'fs_hz', 'sample_rate', 'sampling_rate', 'samplerate')
FORMATS = ('.mat', '.csv', '.wav', '.npz', '.mcap')
TEXT_EXTENSIONS = ('.tsv', '.txt', '.dat')   # read as a text table, as .csv is
# the first bytes of each binary format: MATLAB v5 header text, RIFF, zip (numpy.savez), MCAP magic
MAGIC_BYTES = ((b'MATLAB', '.mat'), (b'RIFF', '.wav'), (b'PK\x03\x04', '.npz'), (b'\x89MCAP', '.mcap'))
MAX_MAT_DEPTH = 8   # struct nesting read (MATLAB writers nest a few levels; a damaged file is cut off)


@dataclass
class Recording:
    signal: np.ndarray          # 1-D float64, m/s^2
    fs_hz: float
    shaft_hz: float | None      # None where the file has no speed
    source: dict = field(default_factory=dict)   # file, channel, fs_hz, duration_s
    speed_rad_s: np.ndarray | None = None        # per-sample shaft speed where the file has one


def load_signal(path, channel=None, fs=None, rpm=None, recover=False) -> Recording:
    """Load one channel of a recording. fs (Hz) and rpm override or supply what the file lacks.

    ``recover``: read a damaged or truncated .mcap bag from its valid chunks (bags.reader).
    """
    path = Path(path)
    if not path.exists():
        raise UserError(f'{path}: no such file')
    if path.is_dir():
        raise UserError(f'{path}: is a directory, expected a recording file')
    if fs is not None and (not np.isfinite(fs) or fs <= 0):
        raise UserError(f'--fs {fs}: must be a positive sampling rate in Hz')
    if rpm is not None and (not np.isfinite(rpm) or rpm <= 0):
        raise UserError(f'--rpm {rpm}: must be a positive shaft speed in rpm')
    ext = recording_format(path)
    readers = {'.mat': _read_mat, '.csv': _read_csv, '.wav': _read_wav, '.npz': _read_npz,
               '.mcap': _read_mcap}
    if recover and ext != '.mcap':
        raise UserError(f'{path}: --recover applies to .mcap bags only')
    rec = readers[ext](path, channel, fs, None if rpm is None else float(rpm) / 60.0, **(
        {'recover': True} if recover else {}))
    sig = np.asarray(rec.signal, dtype=np.float64).ravel()
    if sig.size < 16:
        raise UserError(f'{path}: channel {rec.source.get("channel")!r} holds only {sig.size} samples')
    if not np.all(np.isfinite(sig)):
        raise UserError(f'{path}: channel {rec.source.get("channel")!r} contains NaN or infinite values')
    rec.signal = sig
    rec.source.update(file=str(path), fs_hz=float(rec.fs_hz), duration_s=sig.size / float(rec.fs_hz))
    return rec


def recording_format(path) -> str:
    """The reader a file takes, named by its extension ('.csv' for every text table): the file's own
    extension where it is one of FORMATS or TEXT_EXTENSIONS, else what its first bytes are (the IMS
    bearing data names its files by date and time, '2004.02.12.10.32.39', so a suffix is no type).
    Raises UserError where it is none of them."""
    path = Path(path)
    ext = path.suffix.lower()
    if ext in FORMATS:
        return ext
    if ext in TEXT_EXTENSIONS:
        return '.csv'
    try:
        with open(path, 'rb') as f:
            head = f.read(4096)
    except OSError as exc:
        raise UserError(f'{path}: cannot read ({exc.strerror})') from None
    for magic, fmt in MAGIC_BYTES:
        if head.startswith(magic):
            return fmt
    if head and _is_text(head):
        return '.csv'
    raise UserError(f'{path}: unknown file type: neither its extension ({ext or "none"}) nor its first '
                    'bytes are those of ' + ', '.join(FORMATS + TEXT_EXTENSIONS) + ' (a text table)')


def _is_text(head):
    try:
        text = head.decode('utf-8')
    except UnicodeDecodeError as exc:   # a multi-byte character cut at the end of the head is text
        if exc.start < len(head) - 3:
            return False
        text = head[:exc.start].decode('utf-8')
    return all(c.isprintable() or c in '\t\r\n' for c in text)


def _read_mat(path, channel, fs, shaft_hz):
    check_mat(path)
    try:
        data = scipy.io.loadmat(path)
    except Exception as exc:  # scipy raises several types for truncated or foreign files
        raise UserError(f'{path}: cannot read as a MATLAB file ({type(exc).__name__}: '
                        f'{str(exc).splitlines()[0] if str(exc) else "corrupt"})') from None
    try:
        arrays = _mat_arrays(data)
    except Exception as exc:  # a damaged file can load as structures no MATLAB writer makes
        raise UserError(f'{path}: cannot read as a MATLAB file ({type(exc).__name__} in its '
                        'variables)') from None
    series = {k: v for k, v in arrays.items() if v.size > 16 and np.issubdtype(v.dtype, np.number)}
    want = channel or 'DE'
    if want in series:
        name = want
    else:
        # CWRU names channels X<nnn>_DE_time, X<nnn>_FE_time, X<nnn>_BA_time; the prefix number does
        # not always match the file number (README quirk), so match on the suffix only. A field of a
        # struct matches by its own name (MFPT's bearing.gs: --channel gs).
        hits = sorted(k for k in series if k.upper().endswith(f'_{want.upper()}_TIME')
                      or k.rsplit('.', 1)[-1] == want)
        if not hits and channel is None and len(series) == 1:
            hits = list(series)     # the file's only series (MFPT: bearing.gs)
        if len(hits) != 1:
            known = ', '.join(sorted(series)) or 'none'
            what = 'no' if not hits else 'several'
            raise UserError(f'{path}: {what} channel matching {want!r} (series in file: {known}); '
                            'choose one with --channel')
        name = hits[0]
    with np.errstate(over='ignore'):   # a damaged value overflows to inf: refused as non-finite below
        sig = np.asarray(series[name], dtype=float).ravel() * G_M_S2
    rpm_keys = [k for k in arrays if k.upper().endswith('RPM') and arrays[k].size >= 1]
    shaft = float(np.ravel(arrays[rpm_keys[0]])[0]) / 60.0 if rpm_keys else None
    if shaft is not None and not shaft > 0:
        shaft = None
    shaft = shaft_hz or shaft or _stated_shaft_hz(arrays, name)
    rate, how = (float(fs), 'given') if fs is not None else (None, None)
    if rate is None:
        rate, how = _stated_rate(arrays, name), 'from the file'
    if rate is None:
        rate = infer_cwru_rate(sig, shaft)
        how = 'inferred from the shaft line'
        if rate is None:
            raise UserError(f'{path}: the file does not state its sampling rate and it cannot be '
                            + ('inferred from the shaft lines; give --fs' if shaft else
                               'inferred without a shaft speed (no RPM variable); give --rpm (or --fs)'))
    return Recording(sig, rate, shaft, {'channel': name, 'fs_source': how})


def _mat_arrays(data):
    """name -> array of each variable of a loaded .mat file, the fields of its structs included
    under dotted names: the MFPT Society's files hold the signal in a struct (bearing.gs, its rate in
    bearing.sr), the Paderborn bearing data in struct arrays whose elements name themselves
    (<record>.Y.vibration_1: a Name and a Data field). Index [i] where elements have no name."""
    out = {}

    def walk(name, v, depth):
        if not isinstance(v, np.ndarray) or depth > MAX_MAT_DEPTH:
            return
        if v.dtype.names is None:
            if v.dtype != object:
                out[name] = v
                return
            for i, item in enumerate(v.flat):    # a cell array
                walk(f'{name}[{i}]' if v.size > 1 else name, item, depth + 1)
            return
        fields = v.dtype.names
        for i, element in enumerate(v.flat):
            label = _element_name(element) if {'Name', 'Data'} <= set(fields) else None
            if label is not None:
                walk(f'{name}.{label}', element['Data'], depth + 1)
                continue
            prefix = f'{name}[{i}]' if v.size > 1 else name
            for f in fields:
                walk(f'{prefix}.{f}', element[f], depth + 1)

    for key, value in data.items():
        if not key.startswith('__'):
            walk(key, value, 0)
    return out


def _element_name(element):
    v = element['Name']
    if isinstance(v, np.ndarray) and v.dtype.kind == 'U' and v.size == 1:
        text = str(v.ravel()[0]).strip()
        return text or None
    return None


def _stated_rate(arrays, channel):
    """The sampling rate a scalar beside the channel states (MFPT: bearing.sr), or None."""
    parent = channel.rsplit('.', 1)[0] if '.' in channel else ''
    for key, v in arrays.items():
        head, _, last = key.rpartition('.')
        if head == parent and last.lower() in MAT_RATE_NAMES and v.size == 1 \
                and np.issubdtype(v.dtype, np.number):
            rate = float(np.ravel(v)[0])
            if np.isfinite(rate) and rate > 0:
                return rate
    return None


def _stated_shaft_hz(arrays, channel):
    """The shaft rate in Hz a struct states beside the channel as 'rate' where it states its sampling
    rate under another name (the MFPT Society's files: bearing.rate beside bearing.sr), or None."""
    parent, _, _ = channel.rpartition('.')
    if not parent or _stated_rate(arrays, channel) is None:
        return None
    v = arrays.get(f'{parent}.rate')
    if v is None or v.size != 1 or not np.issubdtype(v.dtype, np.number):
        return None
    hz = float(np.ravel(v)[0])
    return hz if np.isfinite(hz) and hz > 0 else None


def infer_cwru_rate(sig, shaft_hz, candidates=CWRU_RATES_HZ, min_sum_db=20.0):
    """The CWRU rate (12 or 48 kHz) at which the shaft lines sit where the RPM says.

    CWRU .mat files carry no sampling rate and one of its baselines is 48 kHz among 12 kHz files
    (README). Score of a candidate: the summed height (dB over the local median) of the 1x, 2x, 3x
    shaft lines it predicts. At a rate four times too high they fall on 0.25x-0.75x, where a machine
    has no lines (measured: <= 17 dB summed on the 30 fault records); at a rate four times too low they
    fall on 4x, 8x, 12x, which often are lines too. So the highest candidate is taken whose score is
    at least min_sum_db and at least half the best score. Returns None when none qualifies.
    """
    if not shaft_hz:
        return None
    spec = np.abs(np.fft.rfft(sig - sig.mean()))
    n = sig.size
    scores = {}
    for fs in candidates:
        heights = []
        for k in range(1, 4):
            b = k * shaft_hz * n / fs
            lo, hi = int(b * 0.995) - 1, int(b * 1.005) + 2
            wlo, whi = max(1, int(b * 0.8)), int(b * 1.2) + 2
            if whi >= spec.size or lo < 1:
                break
            floor = np.median(spec[wlo:whi])
            heights.append(20 * np.log10(spec[lo:hi].max() / floor) if floor > 0 else 0.0)
        scores[fs] = sum(heights) if len(heights) == 3 else -np.inf
    best = max(scores.values())
    for fs in sorted(candidates, reverse=True):
        if scores[fs] >= min_sum_db and scores[fs] >= 0.5 * best:
            return float(fs)
    return None


def _read_csv(path, channel, fs, shaft_hz):
    header, table = read_text_table(path)
    names = header or [f'col{i}' for i in range(table.shape[1])]
    time_col = next((i for i, h in enumerate(names) if h.lower() in ('t', 't_s', 'time', 'time_s')), None)
    if fs is None and time_col is not None and table.shape[0] > 2:
        dt = np.diff(table[:, time_col])
        if np.all(dt > 0) and np.ptp(dt) < 1e-3 * dt.mean():
            fs = 1.0 / dt.mean()
    if fs is None:
        raise UserError(f'{path}: unknown sampling rate (no evenly spaced time column t/time_s); give --fs')
    data_cols = [i for i in range(table.shape[1]) if i != time_col]
    if channel is not None:
        col = _column(path, str(channel), names)
    else:
        pref = [i for i in data_cols if names[i].lower().startswith('accel')]
        if len(pref) == 0 and len(data_cols) == 1:
            pref = data_cols
        if not pref:
            raise UserError(f'{path}: no usable channel (columns: {", ".join(names)}); '
                            'choose one with --channel (a name or a column index from 0)')
        col = pref[-1] if 'accel_y' not in names else names.index('accel_y')
    return Recording(table[:, col], float(fs), shaft_hz, {'channel': names[col]})


def _column(path, channel, names):
    """The index of the column a --channel names: by its name, else by its index from 0 (a table
    without a header has no names but col0, col1, ...)."""
    if channel in names:
        return names.index(channel)
    if channel.isdigit() and int(channel) < len(names):
        return int(channel)
    raise UserError(f'{path}: no column {channel!r} (columns: {", ".join(names)}; '
                    f'or an index 0..{len(names) - 1})')


def _read_wav(path, channel, fs, shaft_hz):
    try:
        with wave.open(str(path), 'rb') as w:
            nch, width, rate, nframes = w.getnchannels(), w.getsampwidth(), w.getframerate(), w.getnframes()
            raw = w.readframes(nframes)
    except wave.Error as exc:
        if not str(exc).startswith('unknown format'):
            raise UserError(f'{path}: not a readable WAV file (Error: {exc})') from None
        # IEEE float or WAVE_FORMAT_EXTENSIBLE, which this Python's wave module does not read
        rate, a = _read_wav_scipy(path)
    except (EOFError, RuntimeError, ValueError, OverflowError) as exc:
        # the wave module raises a bare RuntimeError for a chunk size beyond the file
        raise UserError(f'{path}: not a readable WAV file ({type(exc).__name__}: {exc})') from None
    else:
        a = _pcm_full_scale(raw, nch, width, path)
    nch = a.shape[1]
    ch = 0
    if channel is not None:
        try:
            ch = int(channel)
        except ValueError:
            raise UserError(f'{path}: WAV channel must be an index 0..{nch - 1}, got {channel!r}') from None
        if not 0 <= ch < nch:
            raise UserError(f'{path}: no WAV channel {ch} (file has {nch})')
    return Recording(a[:, ch], float(fs or rate), shaft_hz, {'channel': str(ch), 'units': 'full scale'})


def _pcm_full_scale(raw, nch, width, path):
    """Integer PCM frames as floats at full scale +-1; 8-bit WAV is unsigned, 16, 24 and 32-bit are
    signed little-endian (24-bit placed in the top bytes of an int32, as scipy returns it)."""
    if width not in (1, 2, 3, 4) or len(raw) < nch * width:
        raise UserError(f'{path}: unsupported WAV sample width {width} bytes or no data')
    usable = len(raw) // (nch * width) * nch * width
    if width == 3:
        b = np.frombuffer(raw[:usable], dtype=np.uint8).reshape(-1, 3).astype(np.int32)
        a = (b[:, 0] << 8) | (b[:, 1] << 16) | (b[:, 2] << 24)
    else:
        a = np.frombuffer(raw[:usable], dtype={1: np.uint8, 2: '<i2', 4: '<i4'}[width])
    return _full_scale(a.reshape(-1, nch))


def _full_scale(a):
    """Samples as floats, full scale +-1: WAV is unitless (the verdict does not depend on the scale,
    velocity does); integers by their container's range, floats as they are."""
    if a.dtype.kind == 'f':
        with np.errstate(invalid='ignore', over='ignore'):
            return a.astype(float)
    x = a.astype(float)
    if a.dtype == np.uint8:
        x -= 128.0
    x /= float(2 ** (8 * a.dtype.itemsize - 1))
    return x


def _read_wav_scipy(path):
    """(rate, frames x channels at full scale +-1) of a WAV file the wave module cannot read."""
    import warnings
    from scipy.io import wavfile
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', wavfile.WavFileWarning)
            rate, data = wavfile.read(str(path))
    except Exception as exc:   # scipy's reader fails on damaged files in ways it does not document
        raise UserError(f'{path}: not a readable WAV file ({type(exc).__name__}: {exc})') from None
    if data.size == 0:
        raise UserError(f'{path}: WAV file holds no samples')
    return rate, _full_scale(data.reshape(data.shape[0], -1))


def _read_npz(path, channel, fs, shaft_hz):
    check_npz(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
        raise UserError(f'{path}: cannot read as .npz ({type(exc).__name__}: {exc})') from None
    name = channel or NPZ_DEFAULT_CHANNEL
    if name not in data or data[name].ndim != 1:
        raise UserError(f'{path}: no 1-D array {name!r} (arrays: {", ".join(sorted(data))}); '
                        'choose one with --channel')
    rate = fs
    if rate is None and 'sample_rate_hz' in data:
        rate = float(np.ravel(data['sample_rate_hz'])[0])
    if rate is None and 't' in data and data['t'].size > 2:
        rate = 1.0 / float(np.mean(np.diff(data['t'])))
    if rate is None or not np.isfinite(rate) or rate <= 0:
        raise UserError(f'{path}: unknown sampling rate (no sample_rate_hz or t); give --fs')
    speed = data.get('speed')
    shaft = None
    if speed is not None and speed.shape == data[name].shape:
        shaft = float(np.mean(speed)) / (2 * np.pi)
    else:
        speed = None
    shaft = shaft_hz or shaft
    source = {'channel': name}
    if 'config_json' in data:
        bearing = json.loads(str(data['config_json'])).get('bearing', {})
        skip = ('set', 'description', 'source')
        source['bearing'] = {'name': bearing.get('set') or 'custom',
                             **{k: v for k, v in bearing.items() if k not in skip}}
    return Recording(data[name], float(rate), shaft, source, speed_rad_s=speed)


def _read_mcap(path, channel, fs, shaft_hz, recover=False):
    # A bag is decoded by bags/ (it needs the ROS message packages); imported here, at call time, so
    # that reading the other formats, and the analysis on top of them, never loads ROS.
    from bearing_twin.bags.vibration import read_vibration
    rec = read_vibration(path, recover=recover)
    rate = float(fs or rec.fs_hz)
    return Recording(np.asarray(rec.signal, dtype=float), rate, shaft_hz or rec.shaft_hz, dict(rec.source),
                     speed_rad_s=rec.speed_rad_s)
