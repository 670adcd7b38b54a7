"""Rainflow counting: ASTM E1049-85 example, equivalence with the raw ``rainflow`` package, peaks."""

import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import rainflow

from jaxtaxi.comfort.rainflow_count import count_cycles

ASTM = json.loads(
    (Path(__file__).resolve().parents[1] / "data" / "standards" / "astm_e1049_rainflow_example.json").read_text()
)


def _by_range(cycles):
    table = defaultdict(float)
    for r, c in zip(cycles.range, cycles.count):
        table[float(r)] += float(c)
    return dict(table)


def test_astm_e1049_example_gives_the_standard_cycle_table_exactly():
    cycles = count_cycles(np.array(ASTM["history_points_A_to_I"], dtype=float))
    expected = {float(k): v for k, v in ASTM["expected_5_4_4_counts_range_to_cycles"].items()}
    assert _by_range(cycles) == expected


def test_astm_e1049_example_events_match_point_labels():
    cycles = count_cycles(np.array(ASTM["history_points_A_to_I"], dtype=float))
    labels = "ABCDEFGHI"
    events = {
        f"{labels[min(s, e)]}-{labels[max(s, e)]}": [float(r), float(c)]
        for r, c, s, e in zip(cycles.range, cycles.count, cycles.start, cycles.end)
    }
    assert events == {k: [float(v[0]), float(v[1])] for k, v in ASTM["expected_events"].items()}


def test_turning_point_thinning_is_exact_against_raw_rainflow():
    rng = np.random.default_rng(7)
    noisy = np.cumsum(rng.standard_normal(5000))
    plateaus = np.round(np.sin(np.linspace(0, 40, 3000)) * 4) + np.repeat([0.0, 1.0, -1.0], 1000)
    for series in (noisy, plateaus, rng.standard_normal(4000)):
        ours = count_cycles(series)
        raw = [(r, c, s, e) for r, _, c, s, e in rainflow.extract_cycles(series)]
        mine = list(zip(ours.range, ours.count, ours.start, ours.end))
        assert [tuple(map(float, m)) for m in mine] == [tuple(map(float, r)) for r in raw]


def test_parabolic_refinement_recovers_peaks_between_samples():
    fs, f = 1024.0, 79.4  # 80 Hz band at 1024 Hz: ~13 samples per period
    t = np.arange(4096) / fs
    series = np.sin(2 * np.pi * f * t + 0.3)
    plain = count_cycles(series).amplitude
    refined = count_cycles(series, refine=True)
    full = refined.count == 1.0
    assert plain.min() < 0.985  # sampled peaks can fall 1 - cos(pi f / fs) = 2.9 % short
    np.testing.assert_allclose(refined.amplitude[full], 1.0, atol=2e-3)
