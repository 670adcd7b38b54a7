"""Vmapped speed sweeps on an accelerator: members per second, where it overtakes the CPU,
memory per member, float64 against float32 (issue 17).

The sweep of `bench_taxi.py` (example aircraft `gbj18.toml`, level runway, constant speeds
10-25 m/s, 1024 Hz output, the default solver: Tsit5 at 1/2048 s) as one vmapped pure
`jaxtaxi.solve` call of N members, on the default JAX device, for each member count and both
precisions, then 32 members on the host CPU for comparison. Each precision runs in a
subprocess of its own: float32 is the pure solve with ``jax_enable_x64`` off (`simulate`
and the checks need float64; the model itself runs in either). Prints, per precision and N:
the compile time, the wall time of one call (the best of two), members per second, simulated
seconds per wall second per member, peak device memory and memory per member; the member
count from which the accelerator beats the CPU per member (a fit of t(N) = t0 + N*t1 to the
accelerator's times); and float32's accuracy against float64 on the first members (worst
one-third-octave band 1-80 Hz [dB] and peak, the comfort-grade budget being 0.1 dB and 1 %).

    python benchmarks/bench_gpu.py                        # members 1,256,1024,8192, 5 s runs
    python benchmarks/bench_gpu.py --quick                # 1 s runs, members 1,16,64 (a CPU smoke test)

On a GPU the whole script takes a few minutes, most of it compilation (one per precision and
member count). Without an accelerator it runs on the CPU and says so.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CPU_MEMBERS = 32
COMPARED = 4  # members whose histories are compared between the precisions


def worker(precision: str, members: list[int], duration: float, out: Path) -> None:
    """Time the sweep for every member count in this process; write a JSON summary and the
    first members' pilot a_z histories (npz) next to it."""
    import jax

    jax.config.update("jax_enable_x64", precision == "float64")
    import jax.numpy as jnp
    import numpy as np

    import jaxtaxi as jt
    from jaxtaxi.sweep.batch import batched_solve

    device = jax.devices()[0]
    model = jt.load_case(jt.example_case_path()).model
    runway = jt.Runway.flat_for(model, jt.Maneuver.constant(25.0, duration))
    sweep = jax.jit(lambda m, v: batched_solve(m, runway, v, v, duration, output_rate=1024.0)[0]["pilot_az"])
    rows, histories = [], None
    for n in members:
        speeds = jnp.linspace(10.0, 25.0, n)  # the same members in both precisions
        start = time.perf_counter()
        az = jax.block_until_ready(sweep(model, speeds))
        compile_s = time.perf_counter() - start
        best = float("inf")
        for _ in range(2):
            start = time.perf_counter()
            jax.block_until_ready(sweep(model, speeds))
            best = min(best, time.perf_counter() - start)
        stats = device.memory_stats() or {}
        peak = stats.get("peak_bytes_in_use")
        finite = bool(np.isfinite(np.asarray(az)).all())
        rows.append({"members": n, "compile_s": compile_s, "wall_s": best, "finite": finite,
                     "peak_bytes": peak, "dtype": str(az.dtype)})
        if n >= COMPARED and histories is None:
            histories = np.asarray(az[:COMPARED], dtype=float)
        print(f"  [{precision}] {n} members: {best:.3f} s (compiled in {compile_s:.1f} s)", file=sys.stderr, flush=True)
    summary = {"precision": precision, "platform": device.platform, "device": getattr(device, "device_kind", str(device)),
               "duration": duration, "rows": rows}
    if histories is not None:
        np.save(out.with_suffix(".npy"), histories)
    out.write_text(json.dumps(summary))


def run_worker(precision: str, members: list[int], duration: float, folder: Path, cpu: bool = False) -> dict:
    out = folder / f"{precision}{'-cpu' if cpu else ''}.json"
    env = dict(os.environ)
    if cpu:
        env["JAX_PLATFORMS"] = "cpu"
    command = [sys.executable, str(Path(__file__).resolve()), "--worker", precision, "--members",
               ",".join(map(str, members)), "--duration", str(duration), "--out", str(out)]
    subprocess.run(command, env=env, check=True)
    summary = json.loads(out.read_text())
    path = out.with_suffix(".npy")
    summary["histories"] = str(path) if path.exists() else None
    return summary


def crossover(rows: list[dict], cpu_per_member: float) -> str:
    """Member count from which the accelerator's time per member beats the CPU's, from a
    least-squares fit t(N) = t0 + N*t1 to its wall times."""
    import numpy as np

    n = np.array([r["members"] for r in rows], dtype=float)
    t = np.array([r["wall_s"] for r in rows])
    t1, t0 = np.polyfit(n, t, 1) if n.size > 1 else (t[0] / n[0], 0.0)
    if t1 >= cpu_per_member:
        return "never (its time per member is above the CPU's at every count)"
    return f"{max(1.0, t0 / (cpu_per_member - t1)):.0f} members (fit t = {t0:.3g} s + N x {t1:.3g} s)"


def accuracy(float64: dict, float32: dict) -> str:
    import numpy as np

    sys.path.insert(0, str(HERE))
    from accuracy import BUDGET_DB, BUDGET_PEAK, band_rms

    if not (float64["histories"] and float32["histories"]):
        return "not compared (fewer than 4 members)"
    a64, a32 = np.load(float64["histories"]), np.load(float32["histories"])
    worst_db = max(float(np.max(np.abs(20 * np.log10(band_rms(b) / band_rms(a))))) for a, b in zip(a64, a32))
    peak = max(abs(float(np.abs(b).max() / np.abs(a).max() - 1)) for a, b in zip(a64, a32))
    verdict = "comfort grade" if worst_db <= BUDGET_DB and peak <= BUDGET_PEAK else "NOT comfort grade"
    return f"worst band {worst_db:.3f} dB, peak {peak:.2%} over {len(a64)} members: {verdict}"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--members", default=None, help="member counts, comma-separated")
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds per member")
    parser.add_argument("--quick", action="store_true", help="1 s runs, members 1,16,64")
    parser.add_argument("--worker", choices=("float64", "float32"), help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    members = [int(m) for m in (args.members or ("1,16,64" if args.quick else "1,256,1024,8192")).split(",")]
    duration = args.duration or (1.0 if args.quick else 5.0)
    if args.worker:
        worker(args.worker, members, duration, args.out)
        return
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        results = {p: run_worker(p, members, duration, folder) for p in ("float64", "float32")}
        on_cpu = results["float64"]["platform"] == "cpu"
        cpu = {} if on_cpu else {p: run_worker(p, [CPU_MEMBERS], duration, folder, cpu=True) for p in results}
        print(f"device: {results['float64']['device']} ({results['float64']['platform']}); "
              f"example aircraft, {duration:g} s per member at 1024 Hz output, fixed 1/2048 s")
        if on_cpu:
            print("  (no accelerator here: the 'device' rows are the CPU, and there is no crossover to find)")
        print(f"{'precision':>9} {'members':>8} {'compile':>8} {'wall':>9} {'members/s':>10} {'sim s/s per member':>19} "
              f"{'peak memory':>12} {'per member':>11}")
        for p, summary in results.items():
            for r in summary["rows"]:
                per = r["wall_s"] / r["members"]
                peak = r["peak_bytes"]
                memory = (f"{peak / 1e9:9.2f} GB", f"{peak / r['members'] / 1e6:8.2f} MB") if peak else ("n/a", "n/a")
                print(f"{p:>9} {r['members']:>8} {r['compile_s']:7.1f}s {r['wall_s']:8.3f}s {1 / per:10.1f} "
                      f"{duration / per:19.1f} {memory[0]:>12} {memory[1]:>11}" + ("" if r["finite"] else "  NON-FINITE"))
        for p in cpu:
            cpu_row = cpu[p]["rows"][0]
            cpu_per = cpu_row["wall_s"] / cpu_row["members"]
            print(f"{p}: host CPU, {CPU_MEMBERS} members: {1 / cpu_per:.1f} members/s; the device overtakes it from "
                  f"{crossover(results[p]['rows'], cpu_per)}")
        print(f"float32 against float64 (device): {accuracy(results['float64'], results['float32'])}")


if __name__ == "__main__":
    main()
