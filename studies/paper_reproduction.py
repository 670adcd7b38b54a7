# %% [markdown]
# # The paper's two simulations on the paper-like jet
#
# A jupytext percent script (open it as a notebook, or run it: `python studies/paper_reproduction.py`).
# Set `JAXTAXI_SMOKE=1` for a quick, coarse run (what the test suite does); `JAXTAXI_STUDY_OUT`
# names the output folder (default `studies/output`).
#
# The reference paper ran two simulations of its aircraft with cold-tire flat spots (40 mm main,
# 15 mm nose) on the San Francisco 28R runway:
#
# * **Sim 1**: 1.5 % damping on every mode, flat spots with sharp edges, one centred tire spring;
#   "discomfort is evidenced in several frequency bands".
# * **Sim 2**: damping by frequency band (its Table 1), rounded edges, 51 springs; peaks "more than
#   0.5 g" at the critical speeds and discomfort only in the 5.65-7.15 Hz (6.3 Hz) band.
#
# Here both run on the paper-like jet (`data/paper_jet.toml`, `data/paper_jet_sim1.toml`; every value
# sourced in `data/README.md`) with a 40 s speed ramp 12 -> 24 m/s through the critical speed on the
# `rough` runway preset (a rough in-service runway, `jaxtaxi.runway.RUNWAY_PRESETS`, sources in
# `data/README.md`; the SF 28R survey itself is not public).
# The flat-spot geometry is taken from the model, so this study follows the tire model as
# it changes. Outputs: `paper_sim1.npz`, `paper_sim2.npz` (standard results files),
# `paper_reproduction.json` and the figures. In the full run the same two set-ups also run on a
# level runway, to tell what the flat spots do from what the runway does.

# %%
import json
import os
import time
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import jaxtaxi as jt  # noqa: E402
from jaxtaxi.atomic import atomic_write_bytes  # noqa: E402
from jaxtaxi.comfort import BOUNDARIES, check_comfort, limit_level, load_az_table  # noqa: E402
from jaxtaxi.comfort.plots import plot_ansi_chart, plot_frequency_chart  # noqa: E402
from jaxtaxi.config import example_case_path  # noqa: E402
from jaxtaxi.constants import STANDARD_GRAVITY as G  # noqa: E402
from jaxtaxi.physics.statics import static_wheel_loads  # noqa: E402
from jaxtaxi.post.plots import save_figure, show_figure  # noqa: E402
from jaxtaxi.post.summary import signal_summary  # noqa: E402
from jaxtaxi.results import simulated_run, write_run  # noqa: E402
from jaxtaxi.runway import runway_preset  # noqa: E402
from jaxtaxi.solver.integrate import SolverOptions  # noqa: E402
from jaxtaxi.solver.linear import ground_modes, stroke_rate_amplitude  # noqa: E402

SMOKE = os.environ.get("JAXTAXI_SMOKE") == "1"
OUT = Path(os.environ.get("JAXTAXI_STUDY_OUT") or Path.home() / "jaxtaxi-studies" / "paper_reproduction")
START_SPEED, END_SPEED = 12.0, 24.0
DURATION = 32.0 if SMOKE else 40.0  # >= 31.2 s: the 1 Hz band needs it
RATE = 256.0 if SMOKE else 1024.0
SOLVER = SolverOptions()  # the default (comfort grade); 1/1024 s would not resolve the nose tires at 24 m/s
START = 100.0  # m of runway before the run starts
RUNWAY_SEED = 1
LIFT_OFF_SHARE = 0.01  # a tire carrying less than 1 % of its static load has lifted off
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## The aircraft and its modes on the gears
#
# The critical speed is where the main tires' flat-spot frequency V / (2 pi R_roll) meets the
# fuselage first vertical bending mode on the gears while taxiing (`ground_modes` with the struts'
# orifices and sliding friction as their equivalent dampers at the stroke rates of a 2 s probe run
# at 18 m/s on a level runway; at rest the seals would stick and stiffen the gears).

# %%
cases = {name: jt.load_case(example_case_path(f)) for name, f in (("sim1", "paper_jet_sim1.toml"),
                                                                   ("sim2", "paper_jet.toml"))}
model2 = cases["sim2"].model
level = jt.Runway.flat(length=500.0, start=-50.0)
free = model2.airframe
pilot = free.station_index("pilot")
below_10 = np.flatnonzero(np.asarray(free.elastic_frequency) < 10.0)
fuselage = int(below_10[np.argmax(np.abs(np.asarray(free.elastic_shapes)[pilot, 2, below_10]))])
fuselage_name = free.elastic_names[fuselage]
probe = jt.Maneuver(18.0, 18.0, 2.0, START)
probe_run = jt.simulate(model2, level, probe, channels=("strut_stroke",))
amplitude = stroke_rate_amplitude(probe_run.time, probe_run.channels["strut_stroke"])
modes = ground_modes(model2, level, START, amplitude)
on_gears = int(np.argmax(modes.airframe_share[:, 3 + fuselage]))
f_free, f_ground = float(free.elastic_frequency[fuselage]), float(modes.frequency_hz[on_gears])
main = model2.gear_names.index("main_left")
rolling_radius = float(model2.gears.tires.rolling_radius[main, 0])
critical_speed = 2 * np.pi * rolling_radius * f_ground
loads = np.asarray(static_wheel_loads(model2))
print(f"fuselage first vertical bending ({fuselage_name}): {f_free:.3f} Hz free-free, {f_ground:.3f} Hz on the "
      f"gears while taxiing (damping {modes.damping_ratio[on_gears]:.4f}; stroke-rate amplitudes "
      f"{np.round(amplitude, 3).tolist()} m/s); critical speed {critical_speed:.2f} m/s")
for f, zeta, name in zip(modes.frequency_hz, modes.damping_ratio, modes.dominant):
    if f < 12:
        print(f"  {f:7.3f} Hz  zeta {zeta:6.4f}  {name}")

# %% [markdown]
# ## Events from the output channels
#
# Wheel lift-off and strut stops are counted here from `tire_force_z` and `strut_stroke` (a shared
# events module will take this over). A tire has lifted off while it carries less than 1 % of its
# static load (the channel includes the wheel unbalance force, so an airborne wheel reads a few
# tens of newtons, not zero); a strut is at a stop while its stroke is below 0 (top-out) or above
# its length (bottoming).


# %%
def _runs(flag: np.ndarray, time_s: np.ndarray) -> tuple[int, list]:
    """Number of stretches where ``flag`` (n_t,) is true and the times they start [s]."""
    starts = np.flatnonzero(np.diff(np.concatenate(([False], flag)).astype(int)) == 1)
    return int(starts.size), [float(time_s[i]) for i in starts[:5]]


def gear_events(time_s, tire_force_z, strut_stroke, model) -> dict:
    """Lift-off fraction per wheel and strut stop events per gear, from the output channels:
    ``tire_force_z`` (n_t, gear, wheel) [N], ``strut_stroke`` (n_t, gear) [m]."""
    static = np.asarray(static_wheel_loads(model))
    lifted = tire_force_z < LIFT_OFF_SHARE * static[None]
    stroke_length = np.asarray(model.gears.strut.stroke)
    events = {"lift_off_fraction": {}, "lift_off_first_time_s": {}, "top_out": {}, "bottoming": {}}
    for g, name in enumerate(model.gear_names):
        events["lift_off_fraction"][name] = [float(f) for f in lifted[:, g].mean(axis=0)]
        first = [float(time_s[np.argmax(lifted[:, g, w])]) if lifted[:, g, w].any() else None for w in range(lifted.shape[2])]
        events["lift_off_first_time_s"][name] = first
        for kind, beyond in (("top_out", -strut_stroke[:, g]), ("bottoming", strut_stroke[:, g] - stroke_length[g])):
            count, starts = _runs(beyond > 0.0, time_s)
            events[kind][name] = {"count": count, "first_times_s": starts, "time_fraction": float((beyond > 0.0).mean()),
                                  "deepest_m": float(max(beyond.max(), 0.0))}
    events["any_lift_off_fraction"] = float(lifted.any(axis=(1, 2)).mean())
    events["stop_events"] = int(sum(e["count"] for kind in ("top_out", "bottoming") for e in events[kind].values()))
    return events


def _finite(value: float):
    """``value``, or None where JSON has no number (a margin of -inf: every cycle below the gate)."""
    return float(value) if np.isfinite(value) else None


# %% [markdown]
# ## The runs

# %%
rough = runway_preset("rough").profile(seed=RUNWAY_SEED).runway()
maneuver = jt.Maneuver.ramp(START_SPEED, END_SPEED, DURATION, start_distance=START)
runs = {"sim1": ("sim1", rough), "sim2": ("sim2", rough)}
if not SMOKE:
    runs |= {"sim1_level": ("sim1", jt.Runway.flat_for(model2, maneuver)), "sim2_level": ("sim2", jt.Runway.flat_for(model2, maneuver))}
results, reports = {}, {}
for tag, (setup, runway) in runs.items():
    case = cases[setup]
    start = time.perf_counter()
    r = jt.simulate(case.model, runway, maneuver, output_rate=RATE, channels=("strut_stroke", "tire_force_z"),
                    solver=SOLVER, progress=True)
    wall = time.perf_counter() - start
    report = check_comfort(r.time, r.pilot_az)
    envelope = np.sqrt(np.convolve(r.pilot_az**2, np.ones(int(RATE)) / RATE, mode="same"))  # 1 s running rms
    peak = int(np.argmax(np.abs(r.pilot_az)))
    near = np.abs(r.speed - critical_speed) <= 0.1 * critical_speed
    in_63 = report.bands[8].rms**2 / max(sum(b.rms**2 for b in report.bands), 1e-300)
    summary = {
        **signal_summary(r.time, r.pilot_az),
        "runway": "rough runway preset, seed 1" if runway is rough else "level",
        "wall_time_s": wall,
        "peak_time_s": float(r.time[peak]),
        "peak_speed_m_s": float(r.speed[peak]),
        "peak_near_critical_speed_g": float(np.abs(r.pilot_az[near]).max() / G) if near.any() else None,
        "largest_response_speed_m_s": float(r.speed[int(np.argmax(envelope))]),
        "largest_1s_rms_g": float(envelope.max() / G),
        "share_of_band_energy_in_6_3_Hz_band": float(in_63),
        "bands_exceeded": {k: report.exceeding(k) for k in BOUNDARIES},
        "discomfort_bands": report.exceeding(),
        "worst_margin_dB": {k: _finite(report.worst(k).margin_db[k]) for k in BOUNDARIES},
        "reduced_comfort_margin_dB_by_band": {f"{b.nominal:g}": _finite(b.margin_db["RC"]) for b in report.bands},
        "events": gear_events(r.time, r.channels["tire_force_z"], r.channels["strut_stroke"], case.model),
    }
    meta = {"jaxtaxi_version": jt.__version__, "case_file": str(case.source), "case": case.raw,
            "study": "studies/paper_reproduction.py", "runway": summary["runway"],
            "maneuver": {"start_speed_m_s": START_SPEED, "end_speed_m_s": END_SPEED, "duration_s": DURATION,
                         "start_distance_m": START},
            "output_rate_hz": RATE, "solver": SOLVER.method, "summary": summary}
    if tag in ("sim1", "sim2"):
        write_run(OUT / f"paper_{tag}.npz", simulated_run(r, case.model, meta))
    results[tag], reports[tag] = (r, summary), report
    print(f"{tag}: peak {summary['peak_pilot_az_g']:.2f} g at {summary['peak_speed_m_s']:.1f} m/s, rms "
          f"{summary['rms_pilot_az_g']:.3f} g, dominant {summary['dominant_frequency_hz']:.2f} Hz, discomfort (RC) in "
          f"{summary['discomfort_bands']}, lift-off {summary['events']['any_lift_off_fraction']:.3f} of the time, "
          f"{summary['events']['stop_events']} strut stop events ({wall:.0f} s)")

# %% [markdown]
# ## The paper's claims

# %%
def claims(s1: dict, s2: dict) -> list:
    """The paper's claims, each with the value of Sim 1 and Sim 2 and whether it holds."""
    near = s2["peak_near_critical_speed_g"]
    return [
        {"claim": "Sim 1: discomfort (reduced comfort exceeded) in several bands (>= 3)",
         "sim1": s1["discomfort_bands"], "sim2": None, "reproduced": len(s1["discomfort_bands"]) >= 3},
        {"claim": "Sim 2: discomfort only in the 6.3 Hz band (5.65-7.15 Hz)",
         "sim1": None, "sim2": s2["discomfort_bands"], "reproduced": s2["discomfort_bands"] == [6.3]},
        {"claim": "Sim 2: pilot a_z above 0.5 g near the critical speed (within 10 %)",
         "sim1": s1["peak_near_critical_speed_g"], "sim2": near, "reproduced": near is not None and near > 0.5},
        {"claim": f"Sim 2: largest response where the main flat-spot frequency crosses the fuselage mode on the gears "
                  f"({critical_speed:.2f} m/s; 1 s running rms, within 1 m/s)",
         "sim1": s1["largest_response_speed_m_s"], "sim2": s2["largest_response_speed_m_s"],
         "reproduced": abs(s2["largest_response_speed_m_s"] - critical_speed) <= 1.0},
        {"claim": "Sim 2 closer to the test than Sim 1: fewer bands with discomfort",
         "sim1": len(s1["discomfort_bands"]), "sim2": len(s2["discomfort_bands"]),
         "reproduced": len(s2["discomfort_bands"]) < len(s1["discomfort_bands"])},
        {"claim": "Sim 1 responds at many frequencies other than 5.7 Hz; Sim 2 mostly at 5.7 Hz (share of the band "
                  "energy in the 6.3 Hz band)",
         "sim1": s1["share_of_band_energy_in_6_3_Hz_band"], "sim2": s2["share_of_band_energy_in_6_3_Hz_band"],
         "reproduced": s2["share_of_band_energy_in_6_3_Hz_band"] > s1["share_of_band_energy_in_6_3_Hz_band"]},
    ]


summaries = {tag: s for tag, (_, s) in results.items()}
table = load_az_table()
report = {
    "study": "studies/paper_reproduction.py",
    "smoke": SMOKE,
    "aircraft": {
        "cases": {name: str(case.source.name) for name, case in cases.items()},
        "airframe_mass_kg": float(free.mass),
        "taxi_mass_kg": float(free.mass) + float(np.sum(model2.gears.axle_mass)),
        "elastic_modes": int(free.elastic_frequency.shape[0]),
        "fuselage_mode": fuselage_name,
        "fuselage_mode_free_free_Hz": f_free,
        "fuselage_mode_on_gears_Hz": f_ground,
        "static_tire_load_N": {g: float(loads[k, 0]) for k, g in enumerate(model2.gear_names)},
        "flat_spot_depth_m": {g: float(model2.gears.tires.flat_spot_depth[k, 0]) for k, g in enumerate(model2.gear_names)},
        "main_rolling_radius_m": rolling_radius,
        "critical_speed_m_s": critical_speed,
    },
    "maneuver": {"start_speed_m_s": START_SPEED, "end_speed_m_s": END_SPEED, "duration_s": DURATION,
                 "output_rate_hz": RATE, "runway_seed": RUNWAY_SEED},
    "comfort": {"verdict_boundary": "RC", "daily_exposure_s": DURATION,
                "note": "record standing for its own length: every exposure is under 1 minute and is judged at the "
                        "1-minute boundary values"},
    "simulations": summaries,
    "claims": claims(summaries["sim1"], summaries["sim2"]),
}
if not SMOKE:
    report["claims_on_a_level_runway"] = claims(summaries["sim1_level"], summaries["sim2_level"])
atomic_write_bytes(OUT / "paper_reproduction.json", json.dumps(report, indent=1).encode())
for c in report["claims"]:
    print(f"{'yes' if c['reproduced'] else 'NO ':3s}  {c['claim']}: Sim 1 {c['sim1']}, Sim 2 {c['sim2']}")

# %% [markdown]
# ## Figures like the paper's Figs. 7 and 8
#
# Side by side, Sim 1 and Sim 2: the pilot a_z time history with the speed, the spectrogram with the
# main flat-spot fundamental and the fuselage mode on the gears, and the ANSI chart (the worst level
# of each band against the boundaries at the exposure it was judged at, 1 minute here). The full
# 20-panel exposure charts are written per simulation.

# %%
def figure_pair(tags: list, title: str) -> Figure:
    fig = Figure(figsize=(13, 10), layout="constrained")
    axes = fig.subplots(3, len(tags), squeeze=False)
    nominal = np.array([b.nominal for b in reports[tags[0]].bands])
    for col, tag in enumerate(tags):
        r, s = results[tag]
        ax = axes[0, col]
        ax.plot(r.time, r.pilot_az / G, lw=0.4)
        ax.axhline(0.5, color="tab:red", lw=0.8, ls="--")
        ax.axhline(-0.5, color="tab:red", lw=0.8, ls="--")
        ax.set(title=f"{tag}: pilot a_z (peak {s['peak_pilot_az_g']:.2f} g)", xlabel="time [s]", ylabel="a_z [g]")
        twin = ax.twinx()
        twin.plot(r.time, r.speed, color="k", lw=0.8)
        twin.axhline(critical_speed, color="tab:green", lw=0.8, ls=":")
        twin.set_ylabel("speed [m/s]")
        ax = axes[1, col]
        nper = int(2 * RATE)
        freq, t_spec, power = _spectrogram(r.pilot_az / G, nper)
        keep = freq <= 40.0
        ax.pcolormesh(t_spec, freq[keep], 10 * np.log10(np.maximum(power[keep], power[keep].max() * 1e-8)), shading="auto")
        ax.plot(r.time, r.speed / (2 * np.pi * rolling_radius), color="w", lw=0.8, ls="--", label="main flat-spot fundamental")
        ax.axhline(f_ground, color="tab:red", lw=0.8, label=f"fuselage mode on the gears {f_ground:.2f} Hz")
        ax.set(title="spectrogram [dB re 1 g^2/Hz]", xlabel="time [s]", ylabel="frequency [Hz]", ylim=(0, 40))
        ax.legend(fontsize=7, loc="upper left")
        ax = axes[2, col]
        rep = reports[tag]
        for key, colour in (("EL", "tab:red"), ("FDP", "tab:orange"), ("RC", "tab:green")):
            at = [b.margin_time["RC"] if b.levels.size else table.time[0] for b in rep.bands]
            limits = [float(limit_level(table, k, at[k], key)) for k in range(len(rep.bands))]
            ax.loglog(nominal, limits, color=colour, label=f"{key} at the judged exposure")
        levels = [b.margin_level["RC"] if b.levels.size else np.nan for b in rep.bands]
        ax.loglog(nominal, levels, "ko-", ms=3, label="worst band level (rainflow amplitude/sqrt 2)")
        exceeded = ", ".join(f"{f:g}" for f in rep.exceeding()) or "none"
        ax.set(title=f"ANSI S3.18 chart; discomfort (RC) in the bands [Hz]:\n{exceeded}",
               xlabel="one-third-octave band [Hz]", ylabel="level [m/s^2 rms]")
        ax.legend(fontsize=7)
        ax.grid(True, which="both", lw=0.3)
    fig.suptitle(title)
    return fig


def _spectrogram(signal, nper):
    from scipy.signal import spectrogram

    return spectrogram(signal, fs=RATE, nperseg=nper, noverlap=nper * 3 // 4)


save_figure(figure_pair(["sim1", "sim2"], "Paper-like jet on the rough runway preset: Sim 1 (left), Sim 2 (right)"),
            OUT / "paper_fig7_8.png")
show_figure(OUT / "paper_fig7_8.png")
if not SMOKE:
    save_figure(figure_pair(["sim1_level", "sim2_level"], "The same on a level runway (flat spots only)"),
                OUT / "paper_fig7_8_level.png")
    show_figure(OUT / "paper_fig7_8_level.png")
for tag in ("sim1", "sim2"):  # the paper's Figs. 7b / 8c (band rms on the boundary curves), then per band
    save_figure(plot_frequency_chart(reports[tag], "FDP"), OUT / f"paper_{tag}_ansi_frequency.png")
    show_figure(OUT / f"paper_{tag}_ansi_frequency.png")
    save_figure(plot_ansi_chart(reports[tag]), OUT / f"paper_{tag}_ansi.png", dpi=90)
    show_figure(OUT / f"paper_{tag}_ansi.png")
print(f"wrote {OUT}")
