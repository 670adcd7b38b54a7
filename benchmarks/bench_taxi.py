"""Taxi-model speed against the baseline a Python user would write, measured side by side.

Example aircraft `data/gbj18.toml` (its 40 mm / 15 mm flat spots, unbalance), level runway,
18 m/s, 1024 Hz output, float64, one process. Prints one table:

- the baselines: scipy `solve_ivp` RK45 at rtol 1e-6 on the independent numpy model
  (`jaxtaxi.testing.numpy_reference`), plain (what a user writes) and with restarts at every
  contact switch (accurate, slow by construction), each with its error against a tight run;
- jaxtaxi: first `simulate` call (compile + run), a single run, a 32-speed vmapped sweep per
  speed, reverse-mode gradients (with respect to 4 band damping ratios, and every float leaf)
  and the forward-mode Jacobian of the 4 ratios (`SolverOptions(adjoint="forward")`), as
  ratios to the forward run, at the default solver and both presets;
- the ratios to the plain baseline (the headline figure) and to the restarting one.

Errors are the relative rms of the pilot a_z history against fixed Tsit5 at 1/16384 s over
the baseline's duration. Timings are medians of ``--repeat`` runs after compilation, except
the forward run and its gradients, which are the minima of interleaved rounds (at least 3;
`timing.interleaved_minimum` says why); never run two benchmarks at once (on a shared machine
every figure moves; the ratios measured in one run are what to compare).

Run: ``python benchmarks/bench_taxi.py`` (about 10 minutes on 2 cores).
"""

import argparse
import dataclasses
import os
import statistics
import time

import jax

jax.config.update("jax_enable_x64", True)

import equinox as eqx  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
from timing import interleaved_minimum  # noqa: E402

import jaxtaxi as jt  # noqa: E402
from jaxtaxi.params import Parameter, ParameterSet  # noqa: E402
from jaxtaxi.testing.numpy_reference import reference_simulate  # noqa: E402

SPEED, RATE = 18.0, 1024.0


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        jax.block_until_ready(jax.tree.leaves(fn()))
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def relative_rms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b**2)))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per JAX run")
    parser.add_argument("--sweep", type=int, default=32, help="speeds in the vmapped sweep")
    parser.add_argument("--reference-duration", type=float, default=1.0, help="simulated seconds for scipy")
    parser.add_argument("--gradient-duration", type=float, default=5.0, help="simulated seconds per gradient")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    model = jt.load_case(jt.example_case_path()).model
    speeds = np.linspace(10.0, 25.0, args.sweep)
    runway = jt.Runway.flat_for(model, jt.Maneuver.constant(float(speeds.max()), args.duration))
    rows = []

    # baselines and their accuracy over the reference duration
    short = jt.Maneuver.constant(SPEED, args.reference_duration)
    y0, _ = jt.equilibrium(model, runway, 0.0)
    tight = jt.simulate(model, runway, short, output_rate=RATE, solver=jt.SolverOptions(max_step=1 / 16384)).pilot_az
    baselines = {}
    for label, events in (("plain", False), ("restarts", True)):
        start = time.perf_counter()
        _, az, stats = reference_simulate(model, runway, short, y0, output_rate=RATE, rtol=1e-6, atol=1e-8,
                                          method="RK45", switch_events=events)
        per_s = (time.perf_counter() - start) / args.reference_duration
        baselines[label] = per_s
        rows.append((f"scipy RK45 rtol 1e-6, {label} ({stats['nfev']} RHS in {args.reference_duration:g} s)",
                     f"{per_s:.3f} s/s", f"error {relative_rms(az, tight):.1e}", "baseline" if label == "plain" else ""))

    presets = {"default (fixed 1/2048 s)": jt.SolverOptions(), "adaptive (rtol 1e-4)": jt.SolverOptions.adaptive(),
               "accurate (fixed 1/4096 s)": jt.SolverOptions.accurate()}
    bands = [(4, 5.5), (5.5, 8), (8, 12), (12, "")]
    params = ParameterSet.build(model, [Parameter(f"airframe.elastic_damping[{a}:{b}Hz]", "logit", 1e-3, 0.9) for a, b in bands])
    theta = params.initial_theta(model)
    grad_man = jt.Maneuver.constant(SPEED, args.gradient_duration)
    grad_runway = jt.Runway.flat_for(model, grad_man)

    def ratio(per_s):
        return f"{baselines['plain'] / per_s:.1f}x plain, {baselines['restarts'] / per_s:.1f}x restarts"

    for name, solver in presets.items():
        man = jt.Maneuver.constant(SPEED, args.duration)
        start = time.perf_counter()
        jt.simulate(model, runway, man, solver=solver)
        first = time.perf_counter() - start
        single = timed(lambda: jt.simulate(model, runway, jt.Maneuver.constant(SPEED + 0.1, args.duration), solver=solver).pilot_az,
                       args.repeat) / args.duration
        error = relative_rms(jt.simulate(model, runway, short, solver=solver).pilot_az, tight)
        start = time.perf_counter()
        jt.sweep_speeds(model, runway, speeds, args.duration, chunk_size=args.sweep, solver=solver)
        sweep_first = time.perf_counter() - start
        sweep = timed(lambda: jt.sweep_speeds(model, runway, speeds + 0.01, args.duration, chunk_size=args.sweep,
                                              solver=solver).pilot_az, 1) / args.duration / args.sweep
        rows += [
            (f"{name}: first simulate call (compile + run {args.duration:g} s)", f"{first:.1f} s", "", ""),
            (f"{name}: single run", f"{single:.4f} s/s", f"error {error:.1e}", ratio(single)),
            (f"{name}: first {args.sweep}-speed sweep call (compile + run)", f"{sweep_first:.1f} s", "", ""),
            (f"{name}: {args.sweep}-speed vmapped sweep, per speed", f"{sweep:.4f} s/s", "", ratio(sweep)),
        ]

        def loss(m, solver=solver):
            saved, _, _ = jt.solve(m, grad_runway, grad_man, output_rate=256.0, solver=solver)
            return jnp.mean(saved["pilot_az"] ** 2)

        forward = jax.jit(lambda th: loss(params.apply(model, th)))
        damping_grad = jax.jit(jax.grad(lambda th: loss(params.apply(model, th))))
        all_grad = eqx.filter_jit(eqx.filter_grad(loss))
        forward(theta).block_until_ready()
        start = time.perf_counter()
        damping_grad(theta).block_until_ready()
        grad_compile = time.perf_counter() - start
        all_grad(model)
        forward_solver = dataclasses.replace(solver, adjoint="forward")
        damping_jac = jax.jit(jax.jacfwd(lambda th: loss(params.apply(model, th), forward_solver)))
        damping_jac(theta).block_until_ready()
        best = interleaved_minimum({"forward": lambda: forward(theta), "damping": lambda: damping_grad(theta),
                                    "all": lambda: all_grad(model), "jac": lambda: damping_jac(theta)},
                                   max(args.repeat, 3))
        t_forward, t_damping, t_all, t_jac = best["forward"], best["damping"], best["all"], best["jac"]
        rows += [
            (f"{name}: forward {args.gradient_duration:g} s at 256 Hz output", f"{t_forward:.2f} s", "", ""),
            (f"{name}: gradient w.r.t. 4 band damping ratios (first call {grad_compile:.0f} s)", f"{t_damping:.2f} s",
             f"{t_damping / t_forward:.2f}x forward", ""),
            (f"{name}: forward-mode (jax.jacfwd) w.r.t. the 4 ratios", f"{t_jac:.2f} s", f"{t_jac / t_forward:.2f}x forward", ""),
            (f"{name}: gradient w.r.t. every float leaf", f"{t_all:.2f} s", f"{t_all / t_forward:.2f}x forward", ""),
        ]

    width = max(len(r[0]) for r in rows)
    print(f"jax {jax.__version__}, {jax.devices()[0].platform} ({os.cpu_count()} cpus), example aircraft GBJ-18 "
          f"(gbj18.toml), level runway, {SPEED:g} m/s, {args.duration:g} s runs, {RATE:g} Hz output, float64")
    for name, value, extra, rat in rows:
        print(f"{name:<{width}}  {value:>11}  {extra:<18} {rat}")


if __name__ == "__main__":
    main()
