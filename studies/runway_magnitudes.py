# %% [markdown]
# # Response magnitudes of the shipped aircraft on the runway presets, against published anchors
#
# A jupytext percent script (open it as a notebook, or run it: `python studies/runway_magnitudes.py`).
# Set `JAXTAXI_SMOKE=1` for a quick, coarse run (what the test suite does).
#
# A comfort verdict is worth something only if the accelerations behind it are of the size real
# aircraft feel. Here every shipped aircraft (`gbj18.toml` with its synthetic modes, the FE
# `gbj18_fe.toml` of the demo, the paper-like `paper_jet.toml`), flat spots removed (unbalance
# kept), rolls at constant speeds of 10-25 m/s on one realisation of each runway preset
# (`jaxtaxi.runway.RUNWAY_PRESETS`, sources in `data/README.md`), with the gear dissipation the
# case files ship (seal and bearing friction, `data/README.md` "Gear dissipation"), and once more on
# the typical runway with the friction off. Anchors:
#
# - **Morris & Hall**, *Recent Studies of Runway Roughness* (NASA SP, 1965): cockpit vertical
#   acceleration within +-0.4 g on rough runway sections;
# - **Sonnenburg**, FAA-RD-75-110 (1976): measured aircraft response "usually far below the
#   criteria levels for human comfort, even on runways known to be rough" (no figure to compare);
# - no measured transport-aircraft taxi acceleration on a named runway was reachable (see
#   `data/README.md`).
#
# Outputs (in `studies/output/`): `runway_magnitudes.json` (every run, pilot and CG peak / rms,
# lift-off, stop contact, within the criterion), `runway_magnitudes.png` (pilot peak against
# speed per preset and case, the +-0.4 g line), and the modes on the gears at small amplitude
# and taxiing (equivalent dampers at the typical runway's stroke rates) of each case.

# %%
import json
import os
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import jaxtaxi as jt  # noqa: E402
from jaxtaxi.atomic import atomic_write_bytes  # noqa: E402
from jaxtaxi.post.plots import save_figure, show_figure  # noqa: E402
from jaxtaxi.post.summary import COCKPIT_CRITERION_G, magnitude_summary  # noqa: E402
from jaxtaxi.runway import runway_preset  # noqa: E402
from jaxtaxi.solver.linear import ground_modes, stroke_rate_amplitude  # noqa: E402
from jaxtaxi.testing.variants import without_flat_spots, without_friction  # noqa: E402

SMOKE = os.environ.get("JAXTAXI_SMOKE") == "1"
OUT = Path(os.environ.get("JAXTAXI_STUDY_OUT") or Path.home() / "jaxtaxi-studies" / "runway_magnitudes")
CASES = ("gbj18_fe.toml",) if SMOKE else ("gbj18.toml", "gbj18_fe.toml", "paper_jet.toml")
PRESETS = ("typical",) if SMOKE else ("smooth", "typical", "rough", "unpaved")
SPEEDS = (15.0,) if SMOKE else (10.0, 15.0, 20.0, 25.0)
DURATION, SETTLE = (4.0, 1.0) if SMOKE else (30.0, 2.0)
SEED = 1
CHANNELS = ("cg_az", "strut_stroke", "tire_force_z")


def runway_for(preset):
    length = 120.0 + max(SPEEDS) * DURATION
    return runway_preset(preset).profile(seed=SEED, length=float(np.ceil(length)), start=-60.0).track


def run(model, runway, speed):
    r = jt.simulate(model, runway, jt.Maneuver.constant(speed, DURATION), channels=CHANNELS)
    summary = magnitude_summary(r.time, {"pilot_az": r.pilot_az, **r.channels}, model.gears.strut.stroke, SETTLE)
    summary["stroke_rate_amplitude_m_s"] = stroke_rate_amplitude(r.time, r.channels["strut_stroke"]).tolist()
    return summary


# %% [markdown]
# ## Every case on every preset

# %%
rows = []
runways = {p: runway_for(p) for p in PRESETS + ("typical",)}
for case in CASES:
    model = without_flat_spots(jt.load_case(jt.config.example_case_path(case)).model)
    variants = [(p, "as shipped", model) for p in PRESETS] + [("typical", "friction off", without_friction(model))]
    for preset, gears, m in variants:
        for v in SPEEDS:
            row = dict(case=case, runway=preset, gears=gears, speed_m_s=v, **run(m, runways[preset], v))
            rows.append(row)
            print(f"{case:15s} {preset:8s} {gears:11s} {v:5.1f} m/s: pilot {row['peak_pilot_az_g']:.3f} / "
                  f"{row['rms_pilot_az_g']:.3f} g, CG {row['peak_cg_az_g']:.3f} / {row['rms_cg_az_g']:.3f} g, "
                  f"lift-off {100 * row['lift_off_fraction']:.1f} %, stops {row['stop_contact']}, "
                  f"{'within' if row['within_criterion'] else 'BEYOND'} +-{COCKPIT_CRITERION_G} g")

# %% [markdown]
# ## The modes on the gears: small amplitude and taxiing
#
# Linearised at rest the orifices damp nothing and the seals stick; while taxiing (the typical
# runway at the middle speed) the orifice and the sliding friction act as their describing-function
# dampers at the run's stroke-rate amplitudes (`jaxtaxi.ground_modes(..., stroke_rate_amplitude=...)`).

# %%
modes = {}
middle = SPEEDS[len(SPEEDS) // 2]
for case in CASES:
    model = jt.load_case(jt.config.example_case_path(case)).model
    amplitude = np.asarray(next(r for r in rows if r["case"] == case and r["runway"] == "typical"
                                and r["gears"] == "as shipped" and r["speed_m_s"] == middle)["stroke_rate_amplitude_m_s"])
    flat = jt.Runway.flat(length=200.0, start=-100.0)
    entry = {"stroke_rate_amplitude_m_s": amplitude.tolist()}
    for key, v in (("small_amplitude", None), ("taxiing", amplitude)):
        g = ground_modes(model, flat, 0.0, v)
        low = g.frequency_hz < 12.0
        entry[key] = [{"frequency_hz": float(f), "damping_ratio": float(z), "dominant": d}
                      for f, z, d in zip(g.frequency_hz[low], g.damping_ratio[low], np.asarray(g.dominant)[low])]
    modes[case] = entry
    print(f"{case}: stroke-rate amplitudes {np.round(amplitude, 3).tolist()} m/s at {middle:g} m/s on the typical runway")
    for key in ("small_amplitude", "taxiing"):
        print(f"  {key:16s}" + "  ".join(f"{m['frequency_hz']:.2f} Hz {100 * m['damping_ratio']:.1f} % ({m['dominant'][:12]})"
                                         for m in entry[key][:5]))

# %% [markdown]
# ## Against the criterion

# %%
fig = Figure(figsize=(4.0 * len(CASES), 3.6), layout="constrained")
axes = fig.subplots(1, len(CASES), squeeze=False)[0]
for ax, case in zip(axes, CASES):
    for preset in PRESETS:
        sel = [r for r in rows if r["case"] == case and r["runway"] == preset and r["gears"] == "as shipped"]
        ax.plot([r["speed_m_s"] for r in sel], [r["peak_pilot_az_g"] for r in sel], "o-", label=f"{preset}")
    sel = [r for r in rows if r["case"] == case and r["gears"] == "friction off"]
    ax.plot([r["speed_m_s"] for r in sel], [r["peak_pilot_az_g"] for r in sel], "k:", marker="x",
            label="typical, friction off")
    ax.axhline(COCKPIT_CRITERION_G, color="red", lw=1, label="±0.4 g (Morris & Hall 1965)")
    ax.set_yscale("log")
    ax.set_xlabel("taxi speed [m/s]")
    ax.set_ylabel("peak pilot a_z [g]")
    ax.set_title(case.removesuffix(".toml"))
axes[0].legend(fontsize=7)
OUT.mkdir(parents=True, exist_ok=True)
save_figure(fig, OUT / "runway_magnitudes.png")
show_figure(OUT / "runway_magnitudes.png")
typical = [r for r in rows if r["runway"] == "typical" and r["gears"] == "as shipped"]
result = {
    "anchor": {"criterion_g": COCKPIT_CRITERION_G, "source": "Morris & Hall, Recent Studies of Runway Roughness, NASA SP 1965"},
    "duration_s": DURATION, "settle_s": SETTLE, "seed": SEED,
    "typical_within_criterion": {case: all(r["within_criterion"] for r in typical if r["case"] == case) for case in CASES},
    "runs": rows, "modes_on_the_gears": modes,
}
atomic_write_bytes(OUT / "runway_magnitudes.json", json.dumps(result, indent=2).encode())
print(json.dumps(result["typical_within_criterion"]))
