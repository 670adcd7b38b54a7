"""Benchmark of the comfort check: exact check on 60 s at 1024 Hz, surrogate forward and gradient.

Run: ``python benchmarks/bench_comfort.py``. Prints median wall times (target: exact < 0.5 s) and
the accuracy figures of the exact check on the same broadband-noise record.
"""

import time

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from jaxtaxi.comfort import band_rms, check_comfort, comfort_cost, make_surrogate  # noqa: E402

FS = 1024.0
DURATION = 60.0
REPEATS = 7


def _median_time(fn, repeats=REPEATS):
    """Median wall time, s, of ``fn()`` over ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    t = np.arange(int(DURATION * FS)) / FS
    rng = np.random.default_rng(0)
    az = 0.3 * rng.standard_normal(t.size) + 1.0 * np.sin(2 * np.pi * 5.7 * t)

    check_comfort(t, az)  # filter design is cached per sample rate; time the steady state
    exact = _median_time(lambda: check_comfort(t, az))
    print(f"exact check, {DURATION:g} s at {FS:g} Hz ({t.size} samples): {exact * 1e3:.1f} ms "
          f"(target < 500 ms) {'OK' if exact < 0.5 else 'SLOW'}")

    start = time.perf_counter()
    bank = make_surrogate(t.size, FS)
    print(f"surrogate setup (band weights, limits): {(time.perf_counter() - start) * 1e3:.1f} ms")
    x = jnp.asarray(az)
    forward = jax.jit(lambda s: comfort_cost(bank, s, 0.05))
    gradient = jax.jit(jax.grad(lambda s: comfort_cost(bank, s, 0.05)))
    for name, fn in (("forward", forward), ("gradient", gradient)):
        start = time.perf_counter()
        jax.block_until_ready(fn(x))
        compile_s = time.perf_counter() - start
        run_s = _median_time(lambda: jax.block_until_ready(fn(x)))
        print(f"surrogate {name}: compile + first call {compile_s * 1e3:.1f} ms, "
              f"then {run_s * 1e3:.2f} ms per call")

    noise = rng.standard_normal(t.size)
    report = check_comfort(t, noise)
    ratio = np.array([b.total_exposure for b in report.bands]) / report.duration
    print(f"white noise: summed exposure / record length per band: min {ratio.min():.3f}, "
          f"max {ratio.max():.3f}")
    exact_rms = np.array([b.rms for b in report.bands])
    err = 20 * np.log10(np.asarray(band_rms(bank, jnp.asarray(noise))) / exact_rms)
    print(f"white noise: surrogate - exact band rms: max |error| {np.abs(err).max():.3f} dB "
          f"(band {report.bands[int(np.abs(err).argmax())].nominal:g} Hz)")


if __name__ == "__main__":
    main()
