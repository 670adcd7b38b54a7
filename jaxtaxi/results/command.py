"""``jaxtaxi convert IN OUT``: a results file (or another tool's record) into another format.

The formats follow the extensions (``.npz``, ``.mat``, ``.nc``, ``.csv``); values (bit for bit),
channel names, units, dims, labels and metadata carry over exactly.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..choices import RESULTS_EXTENSIONS
from ..cli.args import HelpFormatter


def run(args: argparse.Namespace) -> int:
    """Run the ``convert`` subcommand; returns 0 (errors raise; `jaxtaxi.cli.main` reports them)."""
    from ..cli.errors import print_json
    from ..output_paths import check_output_file
    from .formats import format_of, read_run, write_run

    check_output_file(args.output, "OUTPUT")
    format_of(Path(args.output))
    result = read_run(args.input)
    path = write_run(args.output, result)
    assert result.time is not None  # write_run refuses a run without a time axis
    channels, samples = list(result.channels), len(result.time)
    if args.json:
        print_json({"input": str(args.input), "output": str(path), "channels": channels, "samples": samples})
    else:
        print(f"{path}: {samples} samples of {', '.join(channels)}")
    return 0


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``convert`` subcommand to an argparse ``subparsers`` object and return its parser."""
    from ..cli.args import add_json_option

    known = ", ".join(RESULTS_EXTENSIONS)
    parser = subparsers.add_parser(
        "convert",
        help=f"convert a results file between formats ({known})",
        description=__doc__,
        formatter_class=HelpFormatter,
    )
    parser.add_argument("input", help=f"results file or record ({known})")
    parser.add_argument("output", help=f"file to write; its extension picks the format ({known})")
    add_json_option(parser, "the summary (instead of one line)")
    parser.set_defaults(func=run)
    return parser
