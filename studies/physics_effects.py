# %% [markdown]
# # What the tire and gear modelling choices do to the verdict (issue 16)
#
# A jupytext percent script (open it as a notebook, or run it: `python studies/physics_effects.py`).
# Set `JAXTAXI_SMOKE=1` for a quick, coarse run (what the test suite does).
#
# The example aircraft on its FE deck (`gbj18_fe.toml`, the demo's case: 40 mm / 15 mm flat
# spots with fillets, unbalance, strut friction; on a level runway, so the flat spots are the only
# input) at its critical speed, where the main tires' flat-spot frequency V / (2 pi R_roll) meets
# the fuselage bending mode on the gears (taxiing: the struts' orifices and sliding friction as
# their equivalent dampers at a probe run's stroke rates). One modelling choice changes at a time
# against the baseline (the case as shipped):
#
# - **fillets**: sharp flat-spot edges (fillet radius 0) instead of the case's fillets;
# - **rolling radius**: the unloaded radius R instead of R - delta_s/3 at the static load;
# - **friction**: no strut seal and bearing friction (the paper's struts) instead of the case's
#   (mu_s 0.03, mu_b 0.05, breakout 2x: `data/README.md` "Gear dissipation");
# - **leg moments**: a 2.0 m (main) / 1.5 m (nose) lever arm from the attachment to the axle, so
#   the fore-aft tire force also pitches the attachment through the deck's rotations;
# - **phases**: the envelope (worst and median) of random flat-spot phase draws.
#
# Figures: peak and rms pilot a_z and the worst margin of the exact ANSI check against the
# reduced-comfort boundary (dB, > 0 exceeds). Written: `physics_effects.json`, a bar chart.

# %%
import dataclasses
import json
import os
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)

import equinox as eqx  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import jaxtaxi as jt  # noqa: E402
from jaxtaxi.atomic import atomic_write_bytes  # noqa: E402
from jaxtaxi.comfort import check_comfort  # noqa: E402
from jaxtaxi.constants import STANDARD_GRAVITY  # noqa: E402
from jaxtaxi.physics.gear import stack  # noqa: E402
from jaxtaxi.physics.statics import resolve_rolling_radius  # noqa: E402
from jaxtaxi.post.plots import save_figure, show_figure  # noqa: E402
from jaxtaxi.solver.linear import ground_modes, stroke_rate_amplitude  # noqa: E402
from jaxtaxi.sweep.phases import phase_envelope  # noqa: E402
from jaxtaxi.testing.variants import without_friction  # noqa: E402

SMOKE = os.environ.get("JAXTAXI_SMOKE") == "1"
OUT = Path(os.environ.get("JAXTAXI_STUDY_OUT") or Path.home() / "jaxtaxi-studies" / "physics_effects")
DURATION = 4.0 if SMOKE else 32.0  # the exact check needs 31.2 s for its 1 Hz band
DRAWS = 2 if SMOKE else 8
RATE = 512.0

# %% [markdown]
# The case and its critical speed.

# %%
case = jt.load_case(jt.config.example_case_path("gbj18_fe.toml"))
base = case.model
probe = jt.Maneuver.constant(20.0, 2.0)
probe_run = jt.simulate(base, jt.Runway.flat_for(base, probe), probe, output_rate=RATE, channels=("strut_stroke",))
amplitude = stroke_rate_amplitude(probe_run.time, probe_run.channels["strut_stroke"])
modes = ground_modes(base, jt.Runway.flat_for(base, probe), float(probe.start_distance), amplitude)
# the ground mode between 3 and 10 Hz led by the elastic mode that moves the pilot seat most
names = list(base.airframe.mode_names)
pilot_z = np.abs(np.asarray(base.airframe.shapes())[base.pilot_index, 2, :])
candidates = [k for k, name in enumerate(modes.dominant) if name in names[3:] and 3.0 < modes.frequency_hz[k] < 10.0]
lead = max(candidates, key=lambda k: pilot_z[names.index(modes.dominant[k])])
elastic = [lead]
f_mode = float(modes.frequency_hz[lead])
main = [k for k, name in enumerate(base.gear_names) if name.startswith("main")]
r_roll = float(np.asarray(resolve_rolling_radius(base).gears.tires.rolling_radius)[main[0], 0])
critical = 2 * np.pi * r_roll * f_mode
maneuver = jt.Maneuver.constant(float(critical), DURATION)
runway = jt.Runway.flat_for(base, maneuver)
print(f"pilot-seat mode on the gears {f_mode:.3f} Hz ({modes.dominant[elastic[0]]}); main R_roll {r_roll:.5f} m; "
      f"critical speed {critical:.2f} m/s")

# %% [markdown]
# The variants: one change each.

# %%
def sharp(model):
    tires = model.gears.tires
    return eqx.tree_at(lambda m: m.gears.tires.flat_spot_fillet_radius, model, jnp.zeros_like(tires.flat_spot_fillet_radius))


def unloaded_rolling_radius(model):
    tires = model.gears.tires
    n_gears, n_wheels = tires.radius.shape
    wheel = lambda g, w: jax.tree.map(lambda x: x[g, w], tires)  # noqa: E731  (one wheel's Tire)
    given = stack([stack([dataclasses.replace(wheel(g, w), rolling_radius_law="given", rolling_radius=wheel(g, w).radius)
                          for w in range(n_wheels)]) for g in range(n_gears)])
    return eqx.tree_at(lambda m: m.gears.tires, model, given)


def leg_moments(model):
    arms = jnp.array([1.5 if name == "nose" else 2.0 for name in model.gear_names])
    return eqx.tree_at(lambda m: m.gears.lever_arm, model, arms)


VARIANTS = {"baseline (as shipped)": base, "sharp edges": sharp(base), "rolling radius = R": unloaded_rolling_radius(base),
            "no strut friction": without_friction(base), "leg moments": leg_moments(base)}


def figures(model):
    response = jt.simulate(model, runway, maneuver, output_rate=RATE)
    az = np.asarray(response.pilot_az)
    entry = {"peak_g": float(np.max(np.abs(az)) / STANDARD_GRAVITY),
             "rms_g": float(np.sqrt(np.mean(az**2)) / STANDARD_GRAVITY)}
    if DURATION >= 31.2:
        worst = check_comfort(np.asarray(response.time), az).worst("RC")
        entry.update(worst_margin_dB=float(worst.margin_db["RC"]), worst_band_Hz=float(worst.nominal))
    return entry


results = {}
for name, model in VARIANTS.items():
    results[name] = figures(model)
    print(f"{name:28s} {results[name]}")

# %% [markdown]
# The phase envelope (random phases per wheel, rolling radii as in the case).

# %%
if DURATION >= 31.2:
    envelope = phase_envelope(base, runway, maneuver, draws=DRAWS, seed=0, output_rate=RATE).summary()
    for stat in ("worst", "median"):
        results[f"phases: {stat} of {DRAWS}"] = {
            "peak_g": envelope["peak_g"][stat], "rms_g": envelope["rms_g"][stat],
            "worst_margin_dB": envelope["worst_margin_dB"][stat]}
        print(f"phases {stat:6s}                {results[f'phases: {stat} of {DRAWS}']}")

# %%
OUT.mkdir(parents=True, exist_ok=True)
report = {"case": str(case.source), "speed_m_s": float(critical), "duration_s": DURATION, "output_rate_Hz": RATE,
          "fuselage_mode_on_gears_Hz": f_mode, "main_rolling_radius_m": r_roll, "variants": results}
atomic_write_bytes(OUT / "physics_effects.json", json.dumps(report, indent=2).encode())

fig = Figure(figsize=(9, 4), layout="constrained")
ax = fig.add_subplot()
names = list(results)
ax.barh(names, [results[n]["rms_g"] for n in names], color="tab:blue")
ax.set_xlabel("rms pilot a_z [g]")
ax.invert_yaxis()
ax.set_title(f"example aircraft at its critical speed {critical:.1f} m/s ({DURATION:g} s)")
save_figure(fig, OUT / "physics_effects.png")
show_figure(OUT / "physics_effects.png")
print("| variant | peak [g] | rms [g] | worst RC margin [dB] |\n|---|---|---|---|")
for name, r in results.items():
    print(f"| {name} | {r['peak_g']:.2f} | {r['rms_g']:.3f} | {r.get('worst_margin_dB', float('nan')):+.1f} |")
