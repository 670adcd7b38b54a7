"""Timing of compiled functions for the benchmarks: interleaved rounds, minimum of each.

On the 2-vCPU machines these benchmarks run on, one long jitted loop (the 3 s forward run of
the example aircraft at 256 Hz output) ran in one of two modes, 0.26 s or 0.45 s, in the same
process; pinned to one core (``taskset -c 0``) it ran at 0.26-0.28 s every time, so the slow
mode is the threads of the XLA CPU runtime working across cores. Its gradients showed no such
modes (1.00-1.19 s either way). A ratio of medians timed one after the other can therefore be
off by 1.7 times; timing every function once per round, over several rounds, and comparing
minima compares undisturbed runs with undisturbed runs.
"""

import time

import jax


def interleaved_minimum(thunks: dict, rounds: int) -> dict:
    """Minimum wall time [s] of each of ``thunks`` (name -> function of no arguments, already
    compiled), called once per round in turn for ``rounds`` rounds."""
    best = {name: float("inf") for name in thunks}
    for _ in range(rounds):
        for name, thunk in thunks.items():
            start = time.perf_counter()
            jax.block_until_ready(jax.tree.leaves(thunk()))
            best[name] = min(best[name], time.perf_counter() - start)
    return best
