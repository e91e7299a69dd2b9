"""The arithmetic of `bearing-twin bench-realtime`: drops, delays and the paced-loop floor."""
import pytest

from bearing_twin.cli.bench_realtime import figures, paced_loop_lags

FS = 50000.0
CHUNK = 1000                      # samples: 20 ms
NS = 1_000_000_000


def _status(sim_s, cpu_s):
    return {'sample_rate_hz': str(FS), 'sim_time_s': str(sim_s), 'cpu_s': str(cpu_s), 'lag_p99_ms': '4.0',
            'chunk_period_s': '0.02', 'numerics': 'ok'}


def _verdict(verdict, start_ns, end_ns):
    return {'verdict': verdict, 'window_start_ns': str(start_ns), 'window_end_ns': str(end_ns),
            'analysis_time_ms': '20'}


def test_a_lost_chunk_counts_its_samples_and_delays_are_measured_from_the_events():
    t0 = 10 * NS
    stamps = [t0 + k * 20_000_000 for k in range(100) if k != 40]          # chunk 40 never arrived
    chunks = [(s, CHUNK) for s in stamps]
    twin = [(0, _status(5.0, 1.0)), (0, _status(7.0, 1.4))]               # 0.2 CPU s per simulated s
    inject, remove = t0 + 1 * NS, t0 + 2 * NS
    verdicts = [(t0 + int(0.5 * NS), _verdict('healthy', t0, t0 + int(0.5 * NS))),
                (inject + int(0.3 * NS), _verdict('outer_race', inject - NS, inject + int(0.3 * NS))),
                (remove + int(0.6 * NS), _verdict('healthy', remove, remove + int(0.6 * NS)))]
    f = figures(chunks, verdicts, twin, [(inject, 'inject'), (remove, 'remove')], 'outer_race')
    assert f['dropped_samples'] == CHUNK and f['stamp_gaps'] == 1 and f['repeated_samples'] == 0
    assert abs(f['twin_cpu_per_sim_s'] - 0.2) < 1e-12
    assert [round(d, 6) for d in f['detection_delay_s']] == [0.3]
    assert [round(d, 6) for d in f['recovery_delay_s']] == [0.6]
    assert f['false_alarms'] == 0


def test_a_fault_verdict_inside_a_healthy_span_is_a_false_alarm():
    t0 = 10 * NS
    chunks = [(t0 + k * 20_000_000, CHUNK) for k in range(10)]
    verdicts = [(t0 + 3 * NS, _verdict('inner_race', t0 + NS, t0 + 2 * NS))]
    f = figures(chunks, verdicts, [(0, _status(5.0, 1.0))], [(t0 + 5 * NS, 'inject')], 'outer_race')
    assert f['false_alarms'] == 1 and f['dropped_samples'] == 0


def test_the_paced_loop_wakes_at_each_deadline_and_never_early():
    lags = paced_loop_lags(0.01, 0.2)
    assert len(lags) == 20
    assert min(lags) >= 0.0


@pytest.mark.slow
def test_the_paced_probe_reports_what_it_measured_when_stopped_early():
    import time
    from bearing_twin.cli.bench_realtime import _paced_probe_result, _start_paced_probe
    proc = _start_paced_probe(0.01, 60.0)
    time.sleep(3.0)                    # interpreter start-up (~0.1 s), then some deadlines
    res = _paced_probe_result(proc, stop_now=True)
    assert proc.returncode == 0
    assert res is not None and 1 <= res['ticks'] < 6000
    assert 0.0 <= res['lag_p50_ms'] <= res['lag_p99_ms'] <= res['lag_max_ms']


def test_healthy_spans_end_at_the_twins_stamp_of_the_fault_change():
    """The twin applies a fault from the next chunk it computes, stamped before the parameter reply:
    a fault verdict on a window that holds those samples is no false alarm."""
    t0 = 10 * NS
    chunks = [(t0 + k * 20_000_000, CHUNK) for k in range(300)]
    reply = t0 + 5 * NS
    applied = reply - 40_000_000                     # the chunk the twin computed next
    twin = [(t0, {**_status(1.0, 0.2), 'faults': 'none', 'faults_since_ns': str(t0)}),
            (reply - 10_000_000, {**_status(5.0, 1.0), 'faults': 'outer_race',
                                  'faults_since_ns': str(applied)})]
    verdicts = [(reply + NS, _verdict('outer_race', applied - NS, reply - 20_000_000))]
    f = figures(chunks, verdicts, twin, [(reply, 'inject')], 'outer_race')
    assert f['false_alarms'] == 0
    # without the twin's stamp the same window lies inside the healthy span by wall time
    f = figures(chunks, verdicts, [(0, _status(5.0, 1.0))], [(reply, 'inject')], 'outer_race')
    assert f['false_alarms'] == 1
