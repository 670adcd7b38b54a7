"""``jaxtaxi runway``: generate a runway profile from a PSD, or load a measured one.

Writes the profile CSV (units in the header) and a PNG of the elevation and its Welch PSD
against the target PSD, both atomically; ``--json`` prints rms, length and PSD match figures
as one JSON object on stdout.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..choices import RUNWAY_PRESET_NAMES
from ..cli.args import HelpFormatter, positive_float
from ..errors import ParameterError


def register(subparsers) -> None:
    """Add the ``runway`` subcommand to an argparse subparsers object."""
    from ..cli.args import add_json_option

    p = subparsers.add_parser("runway", help="generate (from a PSD) or load a runway profile; CSV + PSD plot",
                              description=__doc__, formatter_class=HelpFormatter)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", choices=RUNWAY_PRESET_NAMES,
                     help="roughness preset: smooth, typical, rough (paved runways), unpaved, or an ISO 8608 class "
                     "mean iso-a ... iso-h (sources: data/README.md, 'Runway presets')")
    src.add_argument("--psd-table", type=Path, metavar="CSV",
                     help="PSD table CSV, header 'frequency [F], psd [D]' (e.g. rad/ft, ft^2/(rad/ft)); needs --sides")
    src.add_argument("--load", type=Path, metavar="CSV", help="measured profile CSV (units in its header, or --units)")
    p.add_argument("--sides", type=int, choices=(1, 2), help="the PSD table is one-sided (1) or two-sided (2)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--length", type=positive_float, default=3600.0, help="profile length [m] (default 3600)")
    p.add_argument("--spacing", type=positive_float, default=0.125, help="sample spacing [m] (default 0.125)")
    p.add_argument("--shortest", type=positive_float, default=0.5, help="shortest generated wavelength [m] (default 0.5)")
    p.add_argument("--longest", type=positive_float, default=300.0, help="longest generated wavelength [m] (default 300)")
    p.add_argument("--method", choices=("sinusoids", "ifft"), default="sinusoids", help="synthesis method")
    p.add_argument("--units", help="units of a headerless --load file: DIST,ELEV, e.g. ft,in (the SF 28R layout)")
    p.add_argument("--remove-slope", action="store_true", help="remove the least-squares mean slope")
    p.add_argument("--out", type=Path, default=Path("runway.csv"), help="output CSV (the PNG goes beside it)")
    p.add_argument("--out-units", default="m,m", help="units of the written CSV: DIST,ELEV (default m,m)")
    add_json_option(p, "the profile's statistics")
    p.set_defaults(func=run)


def _units(text: str | None, option: str):
    if text is None:
        return None
    parts = [u.strip() for u in text.split(",")]
    if len(parts) != 2:
        raise ParameterError(option, text, "two units DIST,ELEV, e.g. ft,in")
    return tuple(parts)


def _target(args):
    from . import psd as P
    from .presets import runway_preset

    if args.preset is not None:
        return runway_preset(args.preset).psd()
    if args.sides is None:
        raise ParameterError("--sides", None, "1 (one-sided) or 2 (two-sided), required with --psd-table")
    return P.read_psd_table(args.psd_table, sides=args.sides)


def build_profile(args):
    from .files import Profile, read_profile
    from .surface import remove_mean_slope
    """(profile, target PSD or None, wavelength band or None) for parsed arguments."""
    from . import psd as P

    if args.load is not None:
        return read_profile(args.load, _units(args.units, "--units"), remove_slope=args.remove_slope), None, None
    psd = _target(args)
    band = (args.shortest, args.longest)
    make = P.sinusoid_profile if args.method == "sinusoids" else P.ifft_profile
    runway = make(psd, args.length, args.spacing, wavelengths=band, seed=args.seed)
    if args.remove_slope:
        runway = remove_mean_slope(runway)
    return Profile(runway, None, f"SYNTHETIC:{psd.name}, {args.method}, seed {args.seed}"), psd, band


def run(args) -> int:
    import jax

    jax.config.update("jax_enable_x64", True)
    from ..cli.errors import print_json
    from ..output_paths import check_output_file
    from ..post.plots import save_figure
    from .files import write_profile
    from .plots import plot_profile
    from .psd import psd_match

    check_output_file(args.out, "--out")
    out_units = _units(args.out_units, "--out-units")
    profile, psd, band = build_profile(args)
    write_profile(args.out, profile, out_units)
    png = args.out.with_suffix(".png")
    save_figure(plot_profile(profile, psd, band), png)
    z = np.asarray(profile.track.elevation)
    summary = {
        "source": profile.source,
        "length_m": float(profile.track.end - profile.track.start),
        "spacing_m": float(profile.track.spacing),
        "n_points": int(z.size),
        "rms_m": float(np.sqrt(np.mean((z - z.mean()) ** 2))),
        "tracks": 1 if profile.right is None else 2,
        "psd_match": psd_match(profile.track, psd, band) if psd is not None else None,
        "csv": str(args.out),
        "png": str(png),
    }
    if args.json:
        print_json(summary)
    else:
        print(f"{summary['source']}\nlength {summary['length_m']:g} m, spacing {summary['spacing_m']:g} m, "
              f"rms {summary['rms_m'] * 1e3:.2f} mm")
        if psd is not None:
            m = summary["psd_match"]
            print(f"PSD match: median Welch/target {m['median_ratio']:.3f}, "
                  f"median |error| {m['median_abs_error']:.3f}, rms target {m['rms_target'] * 1e3:.2f} mm")
        print(f"wrote {args.out} and {png}", file=sys.stderr)
    return 0
