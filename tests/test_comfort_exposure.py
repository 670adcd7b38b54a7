"""Exposure that adds up (leakage from other bands, the rainflow gate) and verdicts that do not move
near a boundary."""

import numpy as np
import pytest

from jaxtaxi.comfort import check_comfort, count_cycles, limit_level, load_az_table
from jaxtaxi.comfort.bands import band_signals, design_filter_bank, third_octave_bands
from jaxtaxi.comfort.errors import ComfortError

BANDS = third_octave_bands()
TABLE = load_az_table()


def _sine(rms, freq, duration, fs, phase=0.3):
    t = np.arange(int(round(duration * fs))) / fs
    return t, rms * np.sqrt(2.0) * np.sin(2 * np.pi * freq * t + phase)


def _totals(report):
    return np.array([b.total_exposure for b in report.bands]) / report.daily_exposure


def test_a_tone_leaking_into_a_lower_band_used_to_count_many_record_lengths():
    """What the leakage rule fixes: a 6.3 Hz tone leaks into the 1 Hz band at about -85 dB, and
    counting each of its cycles as lasting 1/f_m = 1 s gives 6.3 record lengths there."""
    fs = 1024.0
    t, x = _sine(1.0, BANDS.centre[8], 60.0, fs)
    bank = design_filter_bank(fs)
    signal = band_signals(bank, x)[0][int(np.ceil(bank.settle_time[0] * fs)):]
    paper_rule = count_cycles(signal, refine=True).count.sum() / BANDS.centre[0]
    assert paper_rule / (signal.size / fs) == pytest.approx(BANDS.centre[8] / BANDS.centre[0], rel=0.01)
    report = check_comfort(t, x, gate_db=None)  # every leaked cycle counted, at its own period
    assert report.bands[0].total_exposure / report.duration == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize("band", [0, 6, 8, 13, 18])
@pytest.mark.parametrize("level", ["RC 24h", "EL 1min"])
def test_a_pure_tone_adds_up_to_at_most_1_1_record_lengths_in_every_band(band, level):
    """A tone at a band centre, from the lowest (RC 24 h) to the highest (EL 1 min) boundary level:
    no band counts more than 1.1 x the record length. Without the gate the same holds in the three
    bands either side, where the leaked tone is strong (the leakage rule at work); further out the
    leak sinks below -100 dB towards the filters' round-off, whose ripples of a sample or two are
    what the gate is for."""
    rms = TABLE.level(band, "RC")[-1] if level == "RC 24h" else TABLE.level(band, "EL")[0]
    t, x = _sine(rms, BANDS.centre[band], 45.0, 256.0)
    for gate in (-20.0, None):
        report = check_comfort(t, x, gate_db=gate)
        totals = _totals(report)
        judged = totals if gate is not None else totals[max(0, band - 3) : band + 4]
        print(f"tone {BANDS.nominal[band]:g} Hz at {level} ({rms:.3g} m/s^2), gate {gate}: max total "
              f"{judged.max():.3f} x the record over {judged.size} bands")
        assert judged.max() <= 1.1
        assert totals[band] == pytest.approx(1.0, abs=0.03)


def test_broadband_noise_adds_up_to_at_most_1_1_record_lengths():
    fs = 256.0
    t = np.arange(int(120 * fs)) / fs
    x = 0.5 * np.random.default_rng(3).standard_normal(t.size)
    totals = _totals(check_comfort(t, x))
    print("noise: total exposure / record per band:", np.round(totals, 3))
    assert totals.max() <= 1.1
    assert totals.min() > 0.5  # the gate drops only the smallest cycles of the quietest bands


def _near_boundary_signals():
    """Records to scale onto a boundary in one band: a tone near a band edge, a swept tone,
    broadband noise and a tone on noise."""
    fs, duration = 256.0, 40.0
    t = np.arange(int(duration * fs)) / fs
    noise = np.random.default_rng(21).standard_normal(t.size)
    yield "tone 5.7 Hz", t, np.sqrt(2) * np.sin(2 * np.pi * 5.7 * t), 8
    sweep = np.sin(2 * np.pi * (4.0 * t + 0.5 * (8.0 - 4.0) / duration * t**2))
    yield "sweep 4-8 Hz", t, sweep, 8
    yield "noise", t, noise, 10
    yield "tone on noise", t, np.sin(2 * np.pi * 2.05 * t) + 0.2 * noise, 3


@pytest.mark.parametrize("boundary", ["RC", "FDP"])
def test_no_verdict_moves_near_a_boundary(boundary):
    """Each record is scaled to lie 1 dB either side of the boundary in one band (daily exposure 8 h,
    inside the table): the verdict flips with the scale as it must; the gate changes no margin
    above it (bit for bit), so no verdict; and for a band's own content the margin equals the
    paper's rule (cycles / f_m), checked by hand for the tones."""
    daily = 8 * 3600.0
    for name, t, x, band in _near_boundary_signals():
        base = check_comfort(t, x, daily_exposure=daily, gate_db=None).bands[band].margin_db[boundary]
        for offset_db in (-1.0, 1.0):
            scaled = x * 10 ** ((offset_db - base) / 20)
            gated = check_comfort(t, scaled, daily_exposure=daily, boundary=boundary)
            every = check_comfort(t, scaled, daily_exposure=daily, boundary=boundary, gate_db=None)
            for b_gated, b_every in zip(gated.bands, every.bands):
                if b_every.margin_db[boundary] > -20.0:
                    assert b_gated.margin_db[boundary] == b_every.margin_db[boundary], (name, b_gated.nominal)
                assert b_gated.passes(boundary) == b_every.passes(boundary)
            margin = gated.bands[band].margin_db[boundary]
            assert margin == pytest.approx(offset_db, abs=1e-6), name
            assert (BANDS.nominal[band] in gated.exceeding()) == (offset_db > 0), name


@pytest.mark.parametrize("freq", [5.65, 6.31, 7.05])
def test_in_band_tone_margin_is_the_paper_rule_by_hand(freq):
    """A tone anywhere inside the 6.3 Hz band (5.62-7.08 Hz) lasts N/f_m as in the paper: its
    exposure is T_daily * f / f_m, its margin 20 log10(A_b / L(T_daily f / f_m)) with A_b the band
    rms (the tone through the band filter: -3 dB at the edges)."""
    daily = 2 * 3600.0
    t, x = _sine(0.7, freq, 60.0, 256.0)
    band = check_comfort(t, x, daily_exposure=daily).bands[8]
    exposure = daily * freq / BANDS.centre[8]
    for key in ("RC", "FDP", "EL"):
        hand = 20 * np.log10(band.rms / float(limit_level(TABLE, 8, exposure, key)))
        assert band.margin_db[key] == pytest.approx(hand, abs=0.02), key
    assert band.total_exposure == pytest.approx(exposure, rel=0.01)


def test_short_exposures_are_read_at_the_one_minute_boundary_and_nothing_huge_is_printed():
    """A 40 s record of a strong tone: every exposure is under 1 minute, so the margin is the level
    against the 1-minute value in dB (never an extrapolated time ratio like 1e9)."""
    t, x = _sine(11.0, BANDS.centre[8], 40.0, 1024.0)
    report = check_comfort(t, x)
    band = report.bands[8]
    assert band.margin_time["RC"] == 60.0
    assert band.margin_db["RC"] == pytest.approx(20 * np.log10(11.0 / (TABLE.level(8, "RC")[0])), abs=0.05)
    table = report.format_table()
    assert "e+" not in table and "DISCOMFORT" in table and "verdict = RC (reduced comfort)" in table
    numbers = [m for b in report.to_dict()["bands"] for m in b["margin_dB"].values() if m is not None]
    assert max(abs(m) for m in numbers) < 100.0


def test_verdict_boundary_and_daily_exposure_options():
    t, x = _sine(1.0, BANDS.centre[8], 40.0, 512.0)
    rc = check_comfort(t, x)
    fdp = check_comfort(t, x, boundary="FDP")
    assert rc.boundary == "RC" and rc.exceeding() == rc.exceeding("RC") == [6.3]
    assert fdp.exceeding() == fdp.exceeding("FDP") == []
    summary = fdp.to_dict()
    assert summary["verdict_boundary"] == "FDP" and summary["verdict_boundary_name"] == "fatigue-decreased proficiency"
    assert summary["discomfort_bands"] == [] and summary["daily_exposure_s"] == pytest.approx(40.0, rel=1e-3)
    day = check_comfort(t, x, daily_exposure=8 * 3600.0)
    assert day.bands[8].margin_db["FDP"] == pytest.approx(20 * np.log10(1.0 / 0.315), abs=0.05)
    for bad in (0.0, -5.0, 2 * 86400.0, float("nan")):
        with pytest.raises(ComfortError, match=r"daily exposure \[s\] = .* is invalid: expected \(0, 86400\] s"):
            check_comfort(t, x, daily_exposure=bad)
    with pytest.raises(ComfortError, match=r"boundary = 'XX' is invalid"):
        check_comfort(t, x, boundary="XX")


@pytest.mark.slow
def test_the_demo_record_adds_up_to_at_most_1_1_record_lengths():
    """The demo's 40 s ramp (GBJ-18 stick model, 12 -> 24 m/s, flat spots on a level runway): the
    flat-spot resonance leaks into the 4 and 5 Hz bands and, at -85 dB and below, into every lower
    band; every band's exposure adds up to at most 1.1 x the record (1.5 x and 2.2 x before)."""
    import jaxtaxi as jt
    from jaxtaxi.config import example_case_path, load_case

    model = load_case(example_case_path("gbj18_fe.toml")).model
    maneuver = jt.Maneuver.ramp(12.0, 24.0, 40.0)
    response = jt.simulate(model, jt.Runway.flat_for(model, maneuver), maneuver)
    totals = _totals(check_comfort(response.time, response.pilot_az))
    print("demo record: total exposure / record per band:", np.round(totals, 3))
    assert totals.max() <= 1.1
