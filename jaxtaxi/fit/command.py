"""``jaxtaxi fit damping``, ``jaxtaxi fit strut`` and ``jaxtaxi sensitivity``.

- ``jaxtaxi fit damping CASE.toml RECORD``: modal damping ratios from a measured pilot a_z record.
  RECORD is any file ``jaxtaxi comfort`` reads (a CSV with a header naming ``time`` [s],
  ``pilot_az`` and optionally ``speed`` [m/s], a jaxtaxi results file, a .mat/.nc/.npz); the
  speed history is its ``speed`` channel, or ``--speed V`` (constant) or ``--ramp V0 V1``.
  ``--bands 4,5.5,8,12`` (upper band edges [Hz], the last band open) or ``--per-mode``; the fit
  simulates on the case's runway or on synthetic rough realisations (``--rough-seeds 1,2``), and
  measures each band energy's scatter between realisations on 3 more (``--scatter-seeds``).
  Writes ``--out FITTED.toml`` (a case that runs) and ``--history FILE.json|.csv``.
- ``jaxtaxi fit strut CASE.toml --gear main_left,main_right --params orifice_area_compression``
  ``--speeds 12:24:13``: strut tuning for comfort (see `jaxtaxi.fit.strut`), the exact ANSI check
  at every speed before and after, ``--out TUNED.toml``.
- ``jaxtaxi sensitivity CASE.toml --speeds 12:24:7 [--params P1,P2]``: normalised sensitivities
  d ln J / d ln p of the comfort cost (or ``--band HZ`` rms) and a tornado plot (``--plot``).

Progress goes to stderr; ``--json`` prints one JSON object on stdout.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from ..cli.args import HelpFormatter, add_json_option, nonnegative_float, positive_float, positive_int
from ..cli.errors import print_json
from ..cli.float64 import enable_x64
from ..errors import ParameterError
from ..notes import note

SENSITIVITY_HELP = """\
Normalised sensitivities d ln J / d ln p (the percent change of J per percent of p) of the
comfort cost J (smooth maximum over the one-third-octave bands of band rms over the --boundary
limit; or, with --band HZ, that band's rms) at constant taxi speeds, from one reverse-mode pass
through every run, a tornado plot with --plot.

Rows are labelled by the path that selects them, to paste back into --params (or a sweep's
--vary): gears.strut.extended_pressure[main_left], gears.tires.spring_stiffness[nose, 1],
airframe.elastic_damping[4:5.5Hz] (a band: its modes scaled together).
"""


def split_paths(text: str) -> list[str]:
    """Parameter paths separated by commas or semicolons outside their brackets
    (``gears.tires.spring_stiffness[nose, 1],gravity`` is two paths)."""
    paths, depth, current = [], 0, ""
    for ch in text:
        depth += {"[": 1, "]": -1}.get(ch, 0)
        if ch in ",;" and depth == 0:
            paths.append(current.strip())
            current = ""
        else:
            current += ch
    return [p for p in paths + [current.strip()] if p]



def _floats(text: str, option: str, count: int | None = None) -> list[float]:
    """Comma-separated numbers (exactly ``count`` of them when given)."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(option, text, "comma-separated numbers") from None
    if count is not None and len(values) != count:
        raise ParameterError(option, text, f"{count} comma-separated numbers" + (", e.g. 0.3,0.9" if count == 2 else ""))
    return values


def _progress(it, loss, gnorm):
    note(f"  iteration {it:3d}  loss {loss:.6g}  |gradient| {gnorm:.3g}")


def fit_runways(case, record, seeds, lead_in, roughness="typical"):
    """The runways a damping fit simulates on: rough realisations (``seeds``, of the
    ``roughness`` preset), the case's profile, or a level runway long enough for the record."""
    from ..runway import Runway
    from .damping import rough_runways

    v0 = record.start_speed - (record.end_speed - record.start_speed) / record.duration * lead_in
    travel = 0.5 * (v0 + record.end_speed) * (record.duration + lead_in)
    if seeds:
        length = 16.0 * math.ceil((travel + 60.0) / 16.0)
        return rough_runways(seeds, length, roughness=roughness)
    if case.runway is not None:
        return [case.runway]
    return [Runway.flat(length=travel + 60.0, start=-30.0)]


def cmd_fit_damping(args) -> int:
    enable_x64()
    from ..comfort.command import load_input
    from ..config import load_case
    from .case_file import write_damping_case
    from .damping import fit_damping, measured_record

    start = time.perf_counter()
    _check_outputs(args)
    case = load_case(args.case)
    if args.bands is not None and args.per_mode:
        raise ParameterError("--bands/--per-mode", "both", "one of them")
    time_s, accel, units, _, speed = load_input(Path(args.record), args.channel, args.units, args.rate)
    given = [x is not None for x in (speed, args.speed, args.ramp)]
    if sum(given) != 1:
        raise ParameterError("speed history", "a speed column, --speed and --ramp" if sum(given) > 1 else "none",
                             "exactly one of: a speed column in RECORD, --speed V, --ramp V0 V1")
    speed_range = (args.speed, args.speed) if args.speed is not None else (tuple(args.ramp) if args.ramp else None)
    record = measured_record(time_s, accel, units, speed=speed, speed_range=speed_range)
    seeds = [int(s) for s in _floats(args.rough_seeds, "--rough-seeds")] if args.rough_seeds else []
    runways = fit_runways(case, record, seeds, args.lead_in, args.roughness)
    if args.scatter_seeds == "auto":
        scatter_seeds = [max(seeds) + k for k in (1, 2, 3)] if seeds else []
    elif args.scatter_seeds == "none":
        scatter_seeds = []
    else:
        scatter_seeds = [int(s) for s in _floats(args.scatter_seeds, "--scatter-seeds")]
        if not seeds:
            raise ParameterError("--scatter-seeds", args.scatter_seeds, "used with --rough-seeds (further realisations of that roughness)")
    if set(scatter_seeds) & set(seeds):
        raise ParameterError("--scatter-seeds", args.scatter_seeds, f"seeds other than the --rough-seeds {seeds}")
    scatter_runways = fit_runways(case, record, scatter_seeds, args.lead_in, args.roughness) if scatter_seeds else None
    edges = _floats(args.bands, "--bands") if args.bands is not None else None
    note(f"jaxtaxi fit damping: {case.name}: record {record.duration:.1f} s, {record.start_speed:.2f} -> "
          f"{record.end_speed:.2f} m/s, {len(runways)} runway realisation(s); compiling and fitting ...")
    fit = fit_damping(case.model, record, runways, edges=edges, per_mode=args.per_mode, window=args.window,
                      bins_per_octave=args.bins_per_octave, lead_in=args.lead_in, scatter_runways=scatter_runways,
                      method=args.method, max_iter=args.max_iter, progress=_progress)
    summary = fit.to_dict()
    summary["record"] = {"file": str(args.record), "duration_s": record.duration, "start_speed_m_s": record.start_speed,
                         "end_speed_m_s": record.end_speed}
    if args.history:
        summary["history_file"] = str(fit.result.history.write(args.history))
    if args.out and _may_write(args, fit.failure, summary, "fitted_case"):
        bands = None
        if not args.per_mode:
            bands = [(g.upper_hz, z if z is not None else 0.015) for g, z in zip(fit.groups, fit.damping)]
        summary["fitted_case"] = str(write_damping_case(case, fit.mode_damping(), args.out, bands=bands))
    summary["wall_time_s"] = time.perf_counter() - start
    if args.json:
        print_json(summary)
    else:
        print(f"damping fit ({fit.method}): {fit.result.message}; loss {fit.initial_loss:.4g} -> {fit.final_loss:.4g} "
              f"in {fit.result.iterations} iterations, {summary['wall_time_s']:.0f} s")
        for b in summary["bands"]:
            z = "-" if b["damping"] is None else f"{b['damping']:.4f}"
            u = "" if b["relative_uncertainty"] is None else f" +- {b['relative_uncertainty']:.1%} (1 sigma)"
            print(f"  {b['label']:<40} damping {z}{u}  {'identifiable' if b['identifiable'] else 'NOT identifiable'}: {b['reason']}")
        print(f"  measurement noise rms {fit.noise_rms:.4g} m/s^2; reduced chi-square {fit.chi2:.3g}")
        if fit.failure:
            print(f"FIT FAILED: {fit.failure}")
        if summary.get("fitted_case"):
            print(f"fitted case: {summary['fitted_case']}")
    return 0 if fit.failure is None else 3


def _check_outputs(args) -> None:
    """Refuse ``--out`` (and ``--history``) before any work (`jaxtaxi.output_paths`)."""
    from ..output_paths import check_output_file

    if getattr(args, "out", None):
        check_output_file(args.out, "--out")
        if Path(args.out).suffix.lower() != ".toml":
            raise ParameterError("--out", args.out, "a .toml file name (the fitted or tuned case)")
    if getattr(args, "history", None):
        check_output_file(args.history, "--history")
        if Path(args.history).suffix.lower() not in (".json", ".csv"):
            raise ParameterError("--history", args.history, "a .json or .csv file name")
    if getattr(args, "plot", None):
        check_output_file(args.plot, "--plot")


def _may_write(args, failure: str | None, summary: dict, key: str) -> bool:
    """Whether ``--out`` may be written: always for a usable result; for a failed one
    (``failure`` says why) only with ``--write-failed``, else ``summary[key]`` is None and a
    note on stderr says why nothing was written."""
    if failure is None:
        return True
    if args.write_failed:
        note(f"jaxtaxi: --write-failed: writing {args.out} although {failure}")
        return True
    summary[key] = None
    summary["not_written"] = f"{args.out}: not written, the result failed ({failure}); --write-failed writes it anyway"
    note("jaxtaxi: " + summary["not_written"])
    return False


def _case_runway(case, speeds, duration, lead_in):
    """The case's runway (or a level one) for runs at the fastest of ``speeds`` [m/s] over
    ``duration`` [s] after ``lead_in`` [s] (`jaxtaxi.config.Case.runway_for`)."""
    from ..physics.maneuver import Maneuver

    return case.runway_for(Maneuver.constant(float(np.max(speeds)), duration + lead_in))


def cmd_fit_strut(args) -> int:
    enable_x64()
    from ..config import load_case
    from .case_file import write_strut_case
    from .strut import StrutConstraints, critical_speed, exact_margins, strut_parameters, tune_struts

    start = time.perf_counter()
    _check_outputs(args)
    case = load_case(args.case)
    from ..sweep.grid import parse_speeds

    speeds = parse_speeds(args.speeds)
    gears = [g.strip() for g in args.gear.split(",") if g.strip()]
    fields = [p.strip() for p in args.params.split(",") if p.strip()]
    lo, hi = _floats(args.static_stroke, "--static-stroke", count=2)
    constraints = StrutConstraints((lo, hi), args.load_factor)
    strut_parameters(case.model, gears, fields)  # refuse unknown gears and fields before any run
    check_duration = max(args.check_duration, 32.0)
    runway = _case_runway(case, speeds, max(args.duration, check_duration), 2.0)
    note(f"jaxtaxi fit strut: {case.name}: exact ANSI check at {speeds.size} speeds before tuning ...")
    before = exact_margins(case.model, runway, speeds, boundary=args.boundary, duration=check_duration)
    note(f"  worst {args.boundary} margin {before['margin'].max():.3g} at {critical_speed(before):g} m/s; tuning ...")
    tuning = tune_struts(case.model, runway, gears=gears, fields=fields, speeds=speeds, duration=args.duration,
                         boundary=args.boundary, exposure=check_duration, constraints=constraints,
                         max_iter=args.max_iter, progress=_progress)
    note("  exact ANSI check after tuning ...")
    after = exact_margins(tuning.model, runway, speeds, boundary=args.boundary, duration=check_duration)
    summary = tuning.to_dict()
    crit = int(np.argmax(before["margin"]))
    summary["exact_check"] = {
        "boundary": args.boundary, "duration_s": check_duration, "speeds_m_s": speeds.tolist(),
        "margin_before": before["margin"].tolist(), "margin_after": after["margin"].tolist(),
        "band_before_hz": before["band_hz"].tolist(), "band_after_hz": after["band_hz"].tolist(),
        "critical_speed_m_s": float(speeds[crit]),
        "critical_margin_before": float(before["margin"][crit]), "critical_margin_after": float(after["margin"][crit]),
        "worse_at_m_s": speeds[after["margin"] > before["margin"] * (1 + 1e-9)].tolist(),
    }
    holds = all(v["holds"] for v in tuning.constraints_after.values())
    summary["constraints_hold"] = holds
    failure = None if holds else "the constraints do not hold after tuning: " + ", ".join(
        name for name, v in tuning.constraints_after.items() if not v["holds"])
    if args.out and _may_write(args, failure, summary, "tuned_case"):
        model = tuning.model
        values = {(g, f): float(np.asarray(getattr(model.gears.strut, f))[model.gear_names.index(g)]) for g in gears for f in fields}
        summary["tuned_case"] = str(write_strut_case(case, values, args.out))
    summary["wall_time_s"] = time.perf_counter() - start
    if args.json:
        print_json(summary)
    else:
        print(f"strut tuning: {tuning.result.message}; loss {tuning.objective_before:.4g} -> {tuning.objective_after:.4g}")
        for p in summary["parameters"]:
            print(f"  {p['path']:<55} {p['initial']:.5g} -> {p['tuned']:.5g}")
        print(f"exact {args.boundary} margin per speed (before -> after):")
        for v, a, b in zip(speeds, before["margin"], after["margin"]):
            print(f"  {v:6.2f} m/s  {a:8.4g} -> {b:8.4g}")
        print(f"constraints hold: {holds}")
        if summary.get("tuned_case"):
            print(f"tuned case: {summary['tuned_case']}")
    return 0 if holds else 3


def cmd_sensitivity(args) -> int:
    enable_x64()
    from ..config import load_case
    from ..post.plots import save_figure
    from .sensitivity import sensitivities

    _check_outputs(args)
    case = load_case(args.case)
    from ..sweep.grid import parse_speeds

    speeds = parse_speeds(args.speeds)
    chosen = args.params.strip()
    paths = chosen if chosen in ("design", "all") else split_paths(chosen)
    runway = _case_runway(case, speeds, args.duration, 2.0)
    note(f"jaxtaxi sensitivity: {case.name}: {speeds.size} speeds, reverse mode through {args.duration:g} s runs ...")
    result = sensitivities(case.model, runway, speeds, paths=paths, band=args.band, duration=args.duration,
                           boundary=args.boundary)
    summary = result.to_dict()
    if args.plot:
        save_figure(result.tornado(), Path(args.plot))
        summary["figure"] = str(args.plot)
    if args.json:
        print_json(summary)
    else:
        print(result.format_table())
    return 0


def register(subparsers) -> None:
    """Add ``fit`` (with ``damping`` and ``strut``) and ``sensitivity`` to ``subparsers``."""
    from ..choices import RUNWAY_PRESET_NAMES as PRESET_NAMES

    fit = subparsers.add_parser("fit", help="fit modal damping to a record, or tune struts for comfort",
                                description=__doc__, formatter_class=HelpFormatter)
    sub = fit.add_subparsers(dest="fit_command", required=True)

    d = sub.add_parser("damping", help="modal damping ratios from a pilot a_z record")
    d.add_argument("case", help="case TOML file")
    d.add_argument("record", help="record: CSV (time, pilot_az[, speed]) or any results file")
    d.add_argument("--channel", default=None, help="channel of RECORD (default pilot_az, else the only one)")
    d.add_argument("--units", choices=("g", "m/s2"), default=None, help="units of the record where it does not carry them")
    d.add_argument("--rate", type=positive_float, default=None, help="sample rate [Hz] of a record without a time axis")
    d.add_argument("--speed", type=positive_float, default=None, help="constant speed of the record [m/s]")
    d.add_argument("--ramp", type=positive_float, nargs=2, default=None, metavar=("V0", "V1"), help="linear speed ramp [m/s]")
    d.add_argument("--bands", default=None, help="upper band edges [Hz], e.g. 4,5.5,8,12 (the last band is open)")
    d.add_argument("--per-mode", action="store_true", help="one damping ratio per mode")
    d.add_argument("--rough-seeds", default=None, help="fit on synthetic rough runway realisations with these seeds")
    d.add_argument("--roughness", default="typical", choices=PRESET_NAMES,
                   help="roughness preset of the --rough-seeds realisations (default typical: an in-service runway)")
    d.add_argument("--scatter-seeds", default="auto",
                   help="further realisations of --roughness, simulated once to measure how much each band energy "
                        "scatters between realisations (the residual weights; at least 3 realisations in all); "
                        "auto (default): the 3 seeds after the largest --rough-seeds; none: the scatter of a Gaussian "
                        "random signal with the record's spectrum")
    d.add_argument("--window", type=nonnegative_float, default=8.0, help="spectral window [s] (50 %% overlap); 0: whole record")
    d.add_argument("--bins-per-octave", type=positive_float, default=None, help="add fine log-frequency bins (e.g. 12)")
    d.add_argument("--lead-in", type=nonnegative_float, default=5.0, help="seconds simulated before the record and dropped")
    d.add_argument("--method", choices=("lm", "lbfgs", "adam"), default="lm",
                   help="optimiser: Levenberg-Marquardt, L-BFGS or Adam")
    d.add_argument("--max-iter", type=positive_int, default=30, help="iteration cap")
    d.add_argument("--out", default=None, help="fitted case TOML to write (not for a failed fit, see --write-failed)")
    d.add_argument("--write-failed", action="store_true",
                   help="write --out even when the fit failed (a unit error, ratios at their bounds with a poor residual)")
    d.add_argument("--history", default=None, help="write the iteration history (.json or .csv)")
    add_json_option(d, "the fit")
    d.set_defaults(func=_window_option(cmd_fit_damping))

    s = sub.add_parser("strut", help="tune strut parameters for comfort over speeds")
    s.add_argument("case", help="case TOML file")
    s.add_argument("--gear", required=True, help="gear name(s), comma-separated (tied)")
    s.add_argument("--params", required=True, help="Strut field names, comma-separated (e.g. orifice_area_compression)")
    s.add_argument("--speeds", required=True, help="START:STOP:COUNT or V1,V2,... [m/s]")
    s.add_argument("--duration", type=positive_float, default=6.0, help="assessed seconds per tuning run (after a 2 s lead-in)")
    s.add_argument("--check-duration", type=positive_float, default=32.0, help="seconds per exact-check run (>= 32)")
    s.add_argument("--boundary", choices=("RC", "FDP", "EL"), default="FDP", help="ANSI boundary of the comfort cost")
    s.add_argument("--static-stroke", default="0.3,0.9", help="allowed static stroke, fractions of the stroke")
    s.add_argument("--load-factor", type=positive_float, default=2.0, help="no bottoming at this static load factor")
    s.add_argument("--max-iter", type=positive_int, default=15, help="iteration cap")
    s.add_argument("--out", default=None, help="tuned case TOML to write (not when the constraints fail, see --write-failed)")
    s.add_argument("--write-failed", action="store_true", help="write --out even when the constraints do not hold after tuning")
    add_json_option(s, "the tuning")
    s.set_defaults(func=cmd_fit_strut)

    sens = subparsers.add_parser("sensitivity", help="normalised sensitivities of the comfort cost",
                                 description=SENSITIVITY_HELP, formatter_class=HelpFormatter)
    sens.add_argument("case", help="case TOML file")
    sens.add_argument("--speeds", required=True, help="START:STOP:COUNT or V1,V2,... [m/s]")
    sens.add_argument("--params", default="design",
                      help="parameter paths, comma- or ;-separated (commas inside [...] belong to the path), as the table prints them; 'design' (default): "
                           "strut charging, orifices and friction, tire stiffness, damping and flat-spot depth, modal "
                           "damping by Table 1 band; 'all': every float leaf")
    sens.add_argument("--band", type=positive_float, default=None, help="J = rms of this one-third-octave band [Hz] instead of the comfort cost")
    sens.add_argument("--duration", type=positive_float, default=6.0, help="assessed seconds per run (after a 2 s lead-in)")
    sens.add_argument("--boundary", choices=("RC", "FDP", "EL"), default="FDP", help="ANSI boundary of the comfort cost")
    sens.add_argument("--plot", default=None, help="write the tornado plot (PNG)")
    add_json_option(sens, "the sensitivities")
    sens.set_defaults(func=cmd_sensitivity)


def _window_option(command):
    def run(args):
        args.window = None if args.window == 0 else args.window
        return command(args)

    return run
