"""FE assembly and eigen-solve times: the example aircraft (data/gbj18.bdf) and a refined
free-free beam-frame model of at least 3 000 DOFs (target: under 5 s on 2 cores).

Run: python benchmarks/bench_modes.py [--elements N]
"""

import argparse
import tempfile
import time
from pathlib import Path

from jaxtaxi.nastran import craig_bampton, normal_modes, read_fe_model

ROOT = Path(__file__).resolve().parents[1]


def refined_deck(path: Path, n: int) -> Path:
    """Free-free CBEAM fuselage of n elements with a CBAR wing of n // 2 elements and CONM2s;
    three 'gear' stations (one on the fuselage, one on each wing) for the Craig-Bampton interface."""
    cards = ["MAT1,1,7.e10,2.7e10,,2700.", "PBEAM,1,1,1.2e-2,3.e-3,6.e-3,,6.e-3", "PBAR,2,1,1.e-2,2.e-2,2.e-3,3.e-3"]
    nose = int(0.9 * n)
    cards += [("$ station: nose_gear\n" if i == nose else "") + f"GRID,{i + 1},,{20.0 * i / n - 10.0},0.,0."
              for i in range(n + 1)]
    cards += [f"CBEAM,{i + 1},1,{i + 1},{i + 2},0.,0.,1." for i in range(n)]
    cards += [f"CONM2,{10000 + i},{i + 1},,{8000.0 / (n + 1)}" for i in range(n + 1)]
    mid = n // 2 + 1
    half = n // 4
    for side, base in ((1, 20000), (-1, 30000)):
        cards += [(f"$ station: main_gear_{base}\n" if k == max(1, half // 5) else "")
                  + f"GRID,{base + k},,0.,{side * 9.0 * k / half},-0.8" for k in range(1, half + 1)]
        cards += [f"CBAR,{base + k},2,{base + k - 1 if k > 1 else 40000},{base + k},1.,0.,0." for k in range(1, half + 1)]
        cards += [f"CONM2,{base + 5000 + k},{base + k},,{4000.0 / half}" for k in range(1, half + 1)]
    cards += ["GRID,40000,,0.,0.,-0.8", f"RBE2,40001,{mid},123456,40000"]
    path.write_text("SOL 103\nCEND\nBEGIN BULK\n" + "\n".join(cards) + "\nENDDATA\n")
    return path


def timed(label, fn):
    t0 = time.perf_counter()
    out = fn()
    print(f"  {label:<34s} {time.perf_counter() - t0:8.3f} s")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--elements", type=int, default=400, help="fuselage elements of the refined model")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for name, path in (("gbj18", ROOT / "data" / "gbj18.bdf"),
                           ("refined", refined_deck(Path(tmp) / "refined.bdf", args.elements))):
            fe = timed(f"{name}: read + assemble", lambda: read_fe_model(path))
            print(f"  {name}: {fe.n_dof} DOFs")
            modes = timed(f"{name}: 50 normal modes", lambda: normal_modes(fe, n_modes=50))
            gears = [g for s, g in fe.stations.items() if "gear" in s]
            timed(f"{name}: Craig-Bampton (50 + {6 * len(gears)})", lambda: craig_bampton(fe, gears, n_modes=50))
            print(f"  {name}: first elastic {modes.frequencies_hz[~modes.is_rigid][0]:.3f} Hz")


if __name__ == "__main__":
    main()
