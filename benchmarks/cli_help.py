"""Wall time of ``jaxtaxi --help`` and of every subcommand's ``--help`` (a fresh process each,
the installed console script's code path: ``python -m jaxtaxi.cli``), against the interpreter
alone (``python -c pass``) in the same run. Target: under 1 s each.

    python benchmarks/cli_help.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

COMMANDS = ["", "simulate", "demo", "envelope", "examples", "comfort", "convert", "fit damping", "fit strut",
            "sensitivity", "modes", "runway", "sweep"]


def wall(argv: list[str], repeat: int) -> float:
    """The best of ``repeat`` wall times [s] of running ``argv``."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        done = subprocess.run(argv, capture_output=True, text=True)
        best = min(best, time.perf_counter() - start)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(argv)} failed: {done.stderr[-500:]}")
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    base = wall([sys.executable, "-c", "pass"], args.repeat)
    print(f"python -c pass (baseline)        {base:6.3f} s")
    worst = 0.0
    for command in COMMANDS:
        t = wall([sys.executable, "-m", "jaxtaxi.cli", *command.split(), "--help"], args.repeat)
        worst = max(worst, t)
        print(f"jaxtaxi {command + ' --help':<24} {t:6.3f} s ({t / base:4.1f}x the bare interpreter)")
    print(f"slowest {worst:.3f} s: {'within' if worst < 1.0 else 'OVER'} the 1 s target")


if __name__ == "__main__":
    main()
