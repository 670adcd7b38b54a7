"""``jaxtaxi examples``: the shipped example aircraft (installed with jaxtaxi), listed, or copied
into a folder to run and edit (``--copy DIR``: every case file with the modes files and Nastran
decks it names, so the copies run from there)."""

from __future__ import annotations

import argparse
import shutil
import tomllib
from pathlib import Path

from .args import HelpFormatter, add_json_option
from .errors import print_json

CASES = ("gbj18.toml", "gbj18_fe.toml", "paper_jet.toml", "paper_jet_sim1.toml")
"""The shipped cases, in the order they are listed."""
COMPANIONS = ("gbj18_modes.toml", "gbj18.bdf", "paper_jet.bdf")
"""The files the shipped cases name (modes files, Nastran decks)."""


def _title(path: Path) -> str:
    with open(path, "rb") as fh:
        return str(tomllib.load(fh).get("aircraft", {}).get("name", path.stem))


def run(args: argparse.Namespace) -> int:
    """List the shipped cases, or copy them (and their companions) into ``--copy``."""
    from ..data_files import data_file
    from ..errors import ParameterError
    from ..output_paths import check_output_folder

    rows = [{"case": name, "name": _title(data_file(name)), "path": str(data_file(name))} for name in CASES]
    if args.copy:
        folder = check_output_folder(args.copy, "--copy")
        targets = [folder / name for name in (*CASES, *COMPANIONS)]
        present = [str(t) for t in targets if t.exists()]
        if present and not args.force:
            raise ParameterError("--copy", str(folder), f"a folder without the example files ({', '.join(present)} exist; "
                                 "--force replaces them)")
        for name, target in zip((*CASES, *COMPANIONS), targets):
            shutil.copyfile(data_file(name), target)
        for row in rows:
            row["path"] = str(folder / row["case"])
    if args.json:
        print_json({"cases": rows, "copied_to": str(args.copy) if args.copy else None})
    else:
        width = max(len(r["case"]) for r in rows)
        for row in rows:
            print(f"{row['case']:<{width}}  {row['name']}\n{'':<{width}}  {row['path']}")
    return 0


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``examples`` subcommand to an argparse ``subparsers`` object and return its parser."""
    parser = subparsers.add_parser("examples", help="list the shipped example aircraft, or copy them into a folder",
                                   description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--copy", metavar="DIR", default=None, help="copy the example cases (and the files they name) into DIR")
    parser.add_argument("--force", action="store_true", help="with --copy: replace example files already in DIR")
    add_json_option(parser, "the list")
    parser.set_defaults(func=run)
    return parser
