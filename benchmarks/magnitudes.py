"""Are the response magnitudes believable? The shipped aircraft on every runway preset.

Each shipped case (`data/gbj18.toml`, `data/gbj18_fe.toml`, `data/paper_jet.toml`) without flat
spots (unbalance kept, as the case has it) runs at constant speeds on one realisation of each
roughness preset (`jaxtaxi.runway.RUNWAY_PRESETS`: smooth, typical, rough, unpaved), and prints
pilot and CG a_z peak and rms [g] (the first 2 s, the start-up from static equilibrium, left
out), the fraction of the time any wheel is off the ground, and whether any strut touched a
stop (`jaxtaxi.post.summary.magnitude_summary`), against the published anchor: cockpit vertical
acceleration within +-0.4 g (Morris & Hall, "Recent studies of runway roughness", NASA SP 1965:
the limit on rough runway sections). `studies/runway_magnitudes.py` is the study behind the
table in docs/model.md ("Response magnitudes against published anchors").

    python benchmarks/magnitudes.py [--speeds 10,15,20,25] [--duration 15] [--presets typical,rough]
        [--cases gbj18.toml,...] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import time

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402

import jaxtaxi as jt  # noqa: E402
from jaxtaxi.config import example_case_path  # noqa: E402
from jaxtaxi.post.summary import COCKPIT_CRITERION_G, magnitude_summary  # noqa: E402
from jaxtaxi.runway import runway_preset  # noqa: E402
from jaxtaxi.testing.variants import without_flat_spots  # noqa: E402

SETTLE_S = 2.0
CHANNELS = ("cg_az", "strut_stroke", "tire_force_z")


def one_run(model, runway, speed: float, duration: float) -> dict:
    r = jt.simulate(model, runway, jt.Maneuver.constant(speed, duration), channels=CHANNELS)
    return magnitude_summary(r.time, {"pilot_az": r.pilot_az, **r.channels}, model.gears.strut.stroke, SETTLE_S)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--speeds", default="10,15,20,25")
    ap.add_argument("--duration", type=float, default=15.0)
    ap.add_argument("--presets", default="smooth,typical,rough,unpaved")
    ap.add_argument("--cases", default="gbj18.toml,gbj18_fe.toml,paper_jet.toml")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    speeds = [float(v) for v in args.speeds.split(",")]
    rows = []
    print(f"pilot a_z without flat spots, {args.duration:g} s runs (first {SETTLE_S:g} s left out), seed {args.seed}; "
          f"criterion +-{COCKPIT_CRITERION_G} g (Morris & Hall 1965)")
    print("| case | runway | speed [m/s] | pilot peak / rms [g] | CG peak / rms [g] | wheels off the ground | "
          "stop contact | within +-0.4 g |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.cases.split(","):
        case = jt.load_case(example_case_path(name))
        model = without_flat_spots(case.model)
        for preset in args.presets.split(","):
            length = 60.0 + max(speeds) * args.duration + 60.0
            runway = runway_preset(preset).profile(seed=args.seed, length=float(np.ceil(length)), start=-60.0).track
            for v in speeds:
                t0 = time.perf_counter()
                try:
                    row = one_run(model, runway, v, args.duration)
                except jt.ParameterError as err:  # e.g. a case the fixed step cannot integrate
                    row = {"error": str(err)}
                row.update(case=name, runway=preset, speed_m_s=v, wall_s=time.perf_counter() - t0)
                rows.append(row)
                if "error" in row:
                    print(f"| {name} | {preset} | {v:g} | refused: {row['error'][:80]} |")
                    continue
                print(f"| {name} | {preset} | {v:g} | {row['peak_pilot_az_g']:.3f} / {row['rms_pilot_az_g']:.3f} | "
                      f"{row['peak_cg_az_g']:.3f} / {row['rms_cg_az_g']:.3f} | "
                      f"{100 * row['lift_off_fraction']:.1f} % | {'yes' if row['stop_contact'] else 'no'} | "
                      f"{'yes' if row['within_criterion'] else 'NO'} |", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
