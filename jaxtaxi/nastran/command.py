"""``jaxtaxi modes MODEL.bdf``: solve a deck's normal modes as Nastran would, print the mode table
(frequency, generalised mass, dominant direction, participation at the pilot seat and gear
attachments) and write mode-shape plots.

``jaxtaxi modes RESULTS.op2`` (or ``RESULTS.f06``): the same table and plots for the modes of a
SOL 103 run of any model (shells and solids included), read from its OP2 and/or f06 (``--f06``),
with ``--bdf`` (the run's deck) for geometry and station comments when the OP2 holds no geometry
tables. Residual vectors (RESVEC) are listed as static modes; rigid-body modes as rigid.

Stations are the deck's ``$ station: NAME`` grids plus ``--station NAME=GRID``; the pilot is the
station named ``pilot`` and gear attachments are the stations whose names contain ``gear``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..cli.args import HelpFormatter, nonnegative_float, positive_int
from .errors import NastranInputError

if TYPE_CHECKING:
    from .bdf import FEModel
    from .modes import ModalModel

DIRECTIONS = ("x", "y", "z", "rx", "ry", "rz")


def register(subparsers) -> None:
    """Add the ``modes`` sub-command to an argparse subparsers object."""
    from ..cli.args import add_json_option

    parser = subparsers.add_parser("modes", help="normal modes of a Nastran BDF (like SOL 103), or of SOL 103 results (OP2/f06)",
                                   description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("model", type=Path, help="Nastran bulk data file (BDF/DAT), or SOL 103 results (.op2 or .f06)")
    parser.add_argument("--f06", type=Path, default=None, help="the f06 of the run whose OP2 is MODEL")
    parser.add_argument("--bdf", type=Path, default=None, help="the deck of the run whose OP2/f06 is MODEL (geometry, stations)")
    parser.add_argument("--subcase", type=positive_int, default=None, help="subcase of the results (default: the only one)")
    parser.add_argument("--rigid-below", type=nonnegative_float, default=0.1, metavar="HZ",
                        help="results: roots below this frequency are rigid-body modes (default 0.1 Hz)")
    add_json_option(parser, "the mode table")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for mode-shape PNGs (default: MODEL_modes next to the working folder)")
    parser.add_argument("--n-modes", type=positive_int, default=None,
                        help="number of modes (default: the deck's EIGRL/EIGR ND, else 50)")
    parser.add_argument("--station", action="append", default=[], metavar="NAME=GRID",
                        help="extra named station (repeatable)")
    parser.add_argument("--interface", action="append", default=[], metavar="GRID|NAME",
                        help="Craig-Bampton interface grid or station name, all 6 DOFs (repeatable); "
                             "gives the orthonormalised Craig-Bampton basis instead of normal modes")
    parser.add_argument("--no-plots", action="store_true", help="do not write mode-shape plots")
    parser.set_defaults(func=run)


def _stations(geometry, extra: list[str], check=None) -> dict[str, int]:
    """The geometry's named stations plus ``--station NAME=GRID``; ``check(grid, what)`` validates a grid."""
    stations = dict(geometry.stations) if geometry is not None else {}
    for item in extra:
        name, sep, grid = item.partition("=")
        if not sep or not name or not grid.strip().isdigit():
            raise NastranInputError(f"--station {item!r} must be NAME=GRID with an integer grid id")
        stations[name] = int(grid)
    for name, grid in stations.items():
        (check or geometry.grid_index)(grid, f"station {name!r} grid")
    return stations


def dominant_directions(fe: FEModel, model: ModalModel) -> list[str]:
    """Direction (basic x, y, z, rx, ry, rz) holding the largest share of each mode's kinetic energy,
    from the grid-diagonal 6 x 6 mass blocks rotated to basic."""
    energy = np.zeros((6, model.n_modes))
    mass = fe.mass.tocsr()
    for i, gid in enumerate(fe.grid_ids):
        block = mass[6 * i : 6 * i + 6, 6 * i : 6 * i + 6].toarray()
        if not block.any():
            continue
        t = np.zeros((6, 6))
        t[:3, :3] = t[3:, 3:] = fe.cd_axes[i]
        basic = t @ block @ t.T
        s = model.shapes[int(gid)]
        energy += s * (basic @ s)
    return [DIRECTIONS[k] for k in np.argmax(energy, axis=0)]


def mode_table(fe: FEModel, model: ModalModel, stations: dict[str, int]) -> dict:
    """The mode table as a JSON-ready dict (frequencies in Hz, eigenvalues in rad^2/s^2)."""
    from .modes import fe_shapes

    phi = fe_shapes(fe, model)
    gen_mass = np.einsum("ij,ij->j", phi, fe.mass @ phi)
    dominant = dominant_directions(fe, model)
    shapes = model.station_shapes(stations)
    rows = []
    for j in range(model.n_modes):
        rows.append({
            "mode": j + 1,
            "name": model.names[j],
            "rigid": bool(model.is_rigid[j]),
            "frequency_hz": float(model.frequencies_hz[j]),
            "eigenvalue": float(model.eigenvalues[j]),
            "generalized_mass": float(gen_mass[j]),
            "dominant": dominant[j],
            "stations": {name: shapes[k, :, j].tolist() for k, name in enumerate(stations)},
        })
    return {"model": str(fe.source), "kind": model.kind, "n_dof": fe.n_dof, "mass": fe.total_mass(),
            "stations": stations, "modes": rows}


def _print_table(table: dict, out) -> None:
    names = [n for n in table["stations"] if n == "pilot" or "gear" in n] or list(table["stations"])
    size = f"{table['n_dof']} DOFs" if "n_dof" in table else f"{table['n_grids']} output grids"
    mass = "" if table["mass"] is None else f", mass {table['mass']:.6g}"
    print(f"{table['kind']} modes of {table['model']} ({size}{mass})", file=out)
    print("vertical (z) mass-normalised translation at the stations", file=out)
    head = f"{'mode':>4} {'name':>10} {'f [Hz]':>10} {'gen. mass':>10} {'dir':>3} " + " ".join(f"{n[:14]:>14}" for n in names)
    print(head, file=out)
    for row in table["modes"]:
        cells = " ".join(f"{row['stations'][n][2]:>14.4e}" for n in names)
        label = "rigid" if row["rigid"] else f"{row['frequency_hz']:10.4f}"
        print(f"{row['mode']:>4} {row['name'][:10]:>10} {label:>10} {row['generalized_mass']:>10.4g} {row['dominant']:>3} {cells}",
              file=out)


def plot_modes(geometry, model: ModalModel, stations: dict[str, int], folder: Path) -> list[str]:
    """One PNG per elastic mode: side (x-z) and top (x-y) views, undeformed and deformed, of the
    element edges between grids that have shapes (the grids alone when no edge has both ends)."""
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    from ..post.plots import save_figure

    folder.mkdir(parents=True, exist_ok=True)
    xyz = {int(g): x for g, x in zip(geometry.grid_ids, geometry.xyz)}
    shown = sorted(g for g in model.shapes if g in xyz)
    edges = sorted({tuple(sorted((int(a), int(b)))) for a, b in geometry.lines if int(a) in model.shapes and int(b) in model.shapes})
    points = np.array([xyz[g] for g in shown])
    size = float(np.ptp(points, axis=0).max()) if len(points) > 1 else 1.0
    ends = np.array([[xyz[a], xyz[b]] for a, b in edges]).reshape(-1, 2, 3)
    paths = []
    for j in np.flatnonzero(~model.is_rigid):
        moved = np.array([model.shapes[g][:3, j] for g in shown])
        scale = 0.1 * (size or 1.0) / (np.abs(moved).max() or 1.0)
        offset = {g: scale * model.shapes[g][:3, j] for g in shown}
        deformed = ends + np.array([[offset[a], offset[b]] for a, b in edges]).reshape(-1, 2, 3)
        fig = Figure(figsize=(10, 6))
        for ax, (a, b), title in zip(fig.subplots(2, 1), ((0, 2), (0, 1)), ("side view (x-z)", "top view (x-y)")):
            if edges:
                ax.add_collection(LineCollection(list(ends[:, :, [a, b]]), colors="0.75", linewidths=0.6))
                ax.add_collection(LineCollection(deformed[:, :, [a, b]], colors="C0", linewidths=0.9))
            else:
                ax.plot(points[:, a], points[:, b], ".", color="0.75")
                ax.plot(points[:, a] + scale * moved[:, a], points[:, b] + scale * moved[:, b], ".", color="C0")
            for name, g in stations.items():
                d = xyz[g] + offset[g]
                ax.plot(d[a], d[b], "o", color="C3", ms=4)
                ax.annotate(name, (d[a], d[b]), fontsize=7, xytext=(3, 3), textcoords="offset points")
            ax.autoscale_view()
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(title, fontsize=9)
        fig.suptitle(f"{model.names[j]}: {model.frequencies_hz[j]:.3f} Hz (basic axes; deformation scaled)")
        path = folder / f"mode_{j + 1:03d}.png"
        save_figure(fig, path, dpi=110)
        paths.append(str(path))
    return paths


def results_table(run, model: ModalModel, stations: dict[str, int]) -> dict:
    """Mode table of SOL 103 results as a JSON-ready dict; ``generalized_mass`` is Nastran's (LAMA
    or f06) and ``dominant`` the direction (basic x, y, z) of the largest translation over the
    output grids."""
    from .sol103 import run_mass_properties

    shapes = model.station_shapes(stations)
    peak = np.max([np.abs(s[:3]) for s in model.shapes.values()], axis=0)  # (3, n)
    rows = []
    for j in range(model.n_modes):
        rows.append({
            "mode": j + 1,
            "name": model.names[j],
            "rigid": bool(model.is_rigid[j]),
            "static": bool(run.is_static[j]),
            "frequency_hz": float(model.frequencies_hz[j]),
            "eigenvalue": float(run.eigenvalues[j]),
            "generalized_mass": float(run.generalized_mass[j]),
            "dominant": DIRECTIONS[int(np.argmax(peak[:, j]))],
            "stations": {name: shapes[k, :, j].tolist() for k, name in enumerate(stations)},
        })
    mass = run_mass_properties(run).mass if run.gpwg is not None else None
    return {"model": run.source, "kind": model.kind, "n_grids": len(run.grid_ids), "mass": mass,
            "wtmass": run.wtmass, "stations": stations, "modes": rows}


def _results(args):
    from .sol103 import modal_model, read_sol103

    kind = args.model.suffix.lower()
    if kind == ".f06" and args.f06 is not None:
        raise NastranInputError("--f06 goes with MODEL.op2; MODEL is already the f06")
    op2, f06 = (args.model, args.f06) if kind == ".op2" else (None, args.model)
    run = read_sol103(op2, f06, args.bdf, subcase=args.subcase)
    model = modal_model(run, args.rigid_below)
    stations = _stations(run.geometry, args.station, lambda g, what: run.grid_column(g, what))
    return run.geometry, model, results_table(run, model, stations)


def _deck(args):
    from .bdf import read_fe_model
    from .modes import craig_bampton, normal_modes
    for flag in ("f06", "bdf", "subcase"):
        if getattr(args, flag) is not None:
            raise NastranInputError(f"--{flag.replace('_', '-')} is for results (MODEL.op2 or MODEL.f06), not for a BDF")
    fe = read_fe_model(args.model)
    stations = _stations(fe, args.station)
    request = fe.eigen_request
    if args.n_modes is not None or request is None:
        n_modes, band = args.n_modes if args.n_modes is not None else 50, None
    else:
        n_modes, band = request.n_modes, request.band
    if args.interface:
        grids = [stations[i] if i in stations else int(i) if i.isdigit() else None for i in args.interface]
        if None in grids:
            bad = args.interface[grids.index(None)]
            raise NastranInputError(f"--interface {bad!r} is neither a grid id nor a station ({sorted(stations)})")
        model = craig_bampton(fe, grids, n_modes=n_modes, f_range_hz=band)
    else:
        model = normal_modes(fe, n_modes=n_modes, f_range_hz=band)
    return fe, model, mode_table(fe, model, stations)


def run(args) -> int:
    """Run ``jaxtaxi modes``; returns 0 (errors raise; `jaxtaxi.cli.main` reports them)."""
    from ..cli.errors import print_json
    from ..output_paths import check_output_folder
    from ..solver.interrupts import checkpoint

    folder = None
    if not args.no_plots:
        folder = check_output_folder(args.out or Path(f"{Path(args.model).stem}_modes"), "--out")
    if args.model.suffix.lower() in (".op2", ".f06"):
        if args.interface or args.n_modes is not None:
            raise NastranInputError("--interface and --n-modes are for a BDF; results hold the run's own modes")
        geometry, model, table = _results(args)
    else:
        geometry, model, table = _deck(args)
    checkpoint()
    if not args.no_plots and geometry is None:
        print("jaxtaxi modes: no grid geometry, so no plots (give --bdf, or write the OP2 with PARAM,POST,-1)",
              file=sys.stderr)
    elif folder is not None:  # plots asked for
        table["plots"] = plot_modes(geometry, model, table["stations"], folder)
    if args.json:
        print_json(table)
    else:
        _print_table(table, sys.stdout)
        if table.get("plots"):
            print(f"{len(table['plots'])} mode-shape plots in {Path(table['plots'][0]).parent}")
    return 0
