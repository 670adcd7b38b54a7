# %% [markdown]
# # Flat-spot resonance of the example aircraft: speed sweep and damping sensitivity
#
# A jupytext percent script (open it as a notebook, or run it: `python studies/flat_spot_resonance.py`).
# Set `JAXTAXI_SMOKE=1` for a quick, coarse run (what the test suite does).
#
# 1. The modes of the aircraft standing on its gears (the 5.7 Hz free-free fuselage mode moves up).
# 2. A vmapped sweep of constant taxi speeds with flat spots on the main tires: rms pilot a_z
#    against the flat-spot rotation frequency V / (2 pi R_roll).
# 3. Sensitivities at the worst speed by `jax.grad` through the whole simulation: d(rms)/d(zeta) of
#    every elastic mode and d(rms)/d(strut pressure), checked against a finite difference.

# %%
import os
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)

import equinox as eqx  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import jaxtaxi as jt  # noqa: E402
from jaxtaxi.post.plots import save_figure, show_figure  # noqa: E402
from jaxtaxi.solver.integrate import solve  # noqa: E402
from jaxtaxi.solver.linear import ground_modes  # noqa: E402
from jaxtaxi.sweep import sweep_speeds  # noqa: E402

SMOKE = os.environ.get("JAXTAXI_SMOKE") == "1"
OUT = Path(os.environ.get("JAXTAXI_STUDY_OUT") or Path.home() / "jaxtaxi-studies" / "flat_spot_resonance")
DURATION = 2.0 if SMOKE else 8.0
SETTLE = 0.5 if SMOKE else 2.0  # s of start-up transient left out of the rms
RATE = 256.0

# %% [markdown]
# The example aircraft, with 5 mm rounded flat spots on the main tires only (round nose tires,
# no unbalance), so the flat-spot excitation is the only input.

# %%
model = jt.load_case(jt.config.example_case_path()).model
depth = jnp.array([0.0, 0.005, 0.005])[:, None] * jnp.ones((1, 2))
model = eqx.tree_at(lambda m: m.gears.tires.flat_spot_depth, model, depth)
model = eqx.tree_at(lambda m: m.gears.tires.flat_spot_fillet_radius, model, jnp.full((3, 2), 0.1))
model = eqx.tree_at(lambda m: m.gears.tires.unbalance, model, jnp.zeros((3, 2)))
rolling_radius = float(model.gears.tires.rolling_radius[1, 0])
speeds = np.linspace(12.0, 24.0, 4 if SMOKE else 13)
runway = jt.Runway.flat_for(model, jt.Maneuver.constant(speeds.max(), DURATION))

# %%
modes = ground_modes(model, runway)
for f, zeta, name in zip(modes.frequency_hz, modes.damping_ratio, modes.dominant):
    if f < 20:
        print(f"{f:7.3f} Hz  zeta {zeta:6.4f}  {name}")
f_fuselage = modes.frequency_hz[modes.dominant.index("fuselage 1st vertical bending")]

# %% [markdown]
# ## Speed sweep

# %%
sweep = sweep_speeds(model, runway, speeds, DURATION, output_rate=RATE, progress=True)
keep = sweep.time >= SETTLE
rms_g = np.sqrt(np.mean(sweep.pilot_az[:, keep] ** 2, axis=1)) / 9.80665
f_rot = speeds / (2 * np.pi * rolling_radius)
for v, f, r in zip(speeds, f_rot, rms_g):
    print(f"V = {v:5.2f} m/s  f_rot = {f:5.2f} Hz  rms pilot a_z = {r:.4f} g")

fig = Figure(figsize=(7, 4), layout="constrained")
ax = fig.add_subplot()
ax.plot(f_rot, rms_g, "o-")
ax.axvline(f_fuselage, color="tab:red", ls="--", label=f"fuselage mode on the gears, {f_fuselage:.2f} Hz")
ax.axvline(5.7, color="grey", ls=":", label="free-free 5.7 Hz")
ax.set_xlabel("flat-spot rotation frequency V / (2 pi R_roll) [Hz]")
ax.set_ylabel("rms pilot $a_z$ [g]")
ax.legend()
OUT.mkdir(parents=True, exist_ok=True)
save_figure(fig, OUT / "flat_spot_resonance_sweep.png")
show_figure(OUT / "flat_spot_resonance_sweep.png")

# %% [markdown]
# ## Sensitivities at the worst speed (reverse mode through the whole run)

# %%
worst = float(speeds[int(np.argmax(rms_g))])
maneuver = jt.Maneuver.constant(worst, DURATION)
settle = int(SETTLE * RATE)


def rms_pilot(zeta, pressure_scale):
    m = eqx.tree_at(lambda m: m.airframe.elastic_damping, model, zeta)
    m = eqx.tree_at(lambda m: m.gears.strut.extended_pressure, m, m.gears.strut.extended_pressure * pressure_scale)
    az = solve(m, runway, maneuver, output_rate=RATE)[0]["pilot_az"][settle:]
    return jnp.sqrt(jnp.mean(az**2))


zeta0 = model.airframe.elastic_damping
value, (d_zeta, d_pressure) = eqx.filter_jit(jax.value_and_grad(rms_pilot, argnums=(0, 1)))(zeta0, 1.0)
h = 1e-4
fd = (eqx.filter_jit(rms_pilot)(zeta0, 1.0 + h) - eqx.filter_jit(rms_pilot)(zeta0, 1.0 - h)) / (2 * h)
print(f"rms pilot a_z at {worst:.2f} m/s: {float(value) / 9.80665:.4f} g")
print(f"d rms / d(strut pressure scale): {float(d_pressure):.4g} m/s^2 (central difference {float(fd):.4g})")
for name, g in zip(model.airframe.elastic_names, np.asarray(d_zeta)):
    print(f"  d rms / d zeta [{name}] = {g:10.4g} m/s^2")
