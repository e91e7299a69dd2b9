"""The analysis on the twin's own bearings: answers known by construction."""
import pytest

from bearing_twin.analysis.evaluation import evaluate
from bearing_twin.analysis.simulated import simulated_records

pytestmark = pytest.mark.slow          # twin runs of every fault type


def test_large_race_spalls_are_located_and_healthy_runs_stay_healthy():
    ev = evaluate(simulated_records(speeds_rpm=(600.0, 1500.0), lengths_mm=(1.0,), noise_factors=(1.0,),
                                    duration_s=2.0))
    by_label = {}
    for r in ev.results:
        by_label.setdefault(r.label, []).append(r)
    assert len(ev.results) == 2 * 2 * 4
    assert all(r.verdict == 'healthy' for r in by_label['healthy'])
    assert all(r.correct for r in by_label['outer_race'] + by_label['inner_race'])
    # ball faults: a damaged ball strikes both races, so the inner race's family can lead (6203_paper at
    # 1500 rpm: BPFI 60 decades, 2 x BSF 47); half are located, none is called healthy
    assert all(r.verdict != 'healthy' for r in by_label['rolling_element'])
    assert sum(r.correct for r in by_label['rolling_element']) >= 2
    assert ev.counts()['confidently_wrong'] <= 2
