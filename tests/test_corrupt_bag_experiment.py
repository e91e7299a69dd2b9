"""40 seeded damaged copies of a shipped bag through `bearing-twin analyze --json`, as a new user would try.

10 truncations, 10 copies with 20 random byte flips, 10 with one 8-byte overwrite, 10 with 1000
inserted garbage bytes. The mcap library's own reader (validate_crcs=True) says which copies fail a
CRC. Required: no traceback, and no verdict from a copy that fails a CRC. Run with -s for the table.
Also: `view`, `compare` and the player refuse such a copy with one line and write or publish nothing.
"""
import contextlib
import io
import json
import random
import subprocess

import pytest

import corruption as C
from bag_helpers import BIN, REPO, cli
from bearing_twin.cli.main import main

BAG = REPO / 'bags' / 'outer_race_1mm_1500rpm.mcap'
DAMAGE = {'truncate': {}, 'flip': {'flips': 20}, 'overwrite8': {}, 'insert': {'inserted': 1000}}


def crc_fails(path) -> bool:
    from mcap.stream_reader import CRCValidationError, StreamReader
    try:
        with open(path, 'rb') as f:
            for _ in StreamReader(f, validate_crcs=True).records:
                pass
    except CRCValidationError:
        return True
    except Exception:   # the library fails in other ways on other damage: not a CRC verdict
        return False
    return False


def copies(tmp_path, data):
    rng = random.Random(16)
    out = []
    for kind, kw in DAMAGE.items():
        for i in range(10):
            p = tmp_path / f'{kind}_{i}.mcap'
            p.write_bytes(C.damage(data, kind, rng, **kw))
            out.append((kind, p))
    return out


def analyze_in_process(path):
    """(exit code, stdout, stderr, traceback or None) of `bearing-twin analyze PATH --json`."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(['analyze', str(path), '--json'])
    except Exception as exc:        # what a user would see as a traceback
        return 1, out.getvalue(), err.getvalue(), f'{type(exc).__name__}: {exc}'
    return rc, out.getvalue(), err.getvalue(), None


@pytest.mark.parametrize('variant', ['shipped', 'without data-section CRC'])
def test_forty_damaged_copies(tmp_path, variant):
    data = bytearray(BAG.read_bytes())
    if variant != 'shipped':
        # as rosbag2 and older writers leave it: only the chunks and the summary carry CRCs
        pos = next(p for p, op in C.mcap_record_offsets(bytes(data)) if op == 0x0F)
        data[pos + 9:pos + 13] = bytes(4)
    tally = {'tracebacks': 0, 'refused': 0, 'verdicts': 0, 'crc_failing': 0, 'crc_failing_with_verdict': 0}
    rows = []
    for _kind, p in copies(tmp_path, bytes(data)):
        rc, out, err, tb = analyze_in_process(p)
        bad_crc = crc_fails(p)
        tally['crc_failing'] += bad_crc
        if tb is not None:
            tally['tracebacks'] += 1
        elif rc == 2:
            assert len(err.strip().splitlines()) == 1, err
            tally['refused'] += 1
        else:
            assert rc == 0
            verdict = json.loads(out)['verdict']
            tally['verdicts'] += 1
            tally['crc_failing_with_verdict'] += bad_crc
            rows.append(f'{p.name}: {verdict}')
        rows.append(f'{p.name}: exit {rc}, CRC {"fails" if bad_crc else "holds"}: '
                    f'{(tb or err.strip() or "verdict")[:150]}')
    print(f'\n{variant}: {tally}\n' + '\n'.join(rows))
    assert tally['tracebacks'] == 0 and tally['crc_failing_with_verdict'] == 0, tally
    if variant == 'shipped':
        assert tally['verdicts'] == 0, tally      # every byte is under a CRC: every copy is refused


def test_view_compare_player_refuse_a_damaged_copy(tmp_path):
    data = bytearray(BAG.read_bytes())
    data[len(data) // 2] ^= 0x10                # inside the second chunk
    bad = tmp_path / 'bad.mcap'
    bad.write_bytes(bytes(data))
    rrd = tmp_path / 'bad.rrd'
    for args in (['view', bad, '--rrd', rrd], ['compare', bad, '--twin', 'default'], ['analyze', bad]):
        rc, out, err = cli(*args)
        assert rc == 2 and len(err.strip().splitlines()) == 1 and 'CRC mismatch' in err, (args, err)
    assert not rrd.exists()
    r = subprocess.run([str(BIN / 'player'), str(bad)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and 'corrupt MCAP bag' in r.stderr and 'published' not in r.stderr, r.stderr
    # --recover: the two valid chunks, and what was dropped
    rc, out, err = cli('analyze', bad, '--recover', '--json')
    assert rc == 0, err
    res = json.loads(out)
    assert 'dropped' in res['source']['recovery'] and 'CRC mismatch' in res['source']['recovery']
