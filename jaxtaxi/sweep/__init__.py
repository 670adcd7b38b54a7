"""Sweeps for design studies: many taxi runs in compiled, vmapped chunks.

- `sweep_speeds` (Python): one run per speed, in memory; failed members get a status and a
  diagnosis instead of costing the others their results.
- Every member is checked as `jaxtaxi.simulate` checks a run (`jaxtaxi.sweep.checks`: set-up
  physics, run budget, stiffness); a refused member gets the status ``refused`` and is not
  integrated.
- `plan_sweep` / `run_sweep` (behind ``jaxtaxi sweep``): speeds times parameter grids
  (`Grid`, `Vary`), a resumable NetCDF store (`jaxtaxi.sweep.store`), per-member summaries in
  worker processes, several devices and processes (`jaxtaxi.sweep.devices`), figures
  (`jaxtaxi.sweep.plots`).

Modules: ``speeds`` (sweep_speeds), ``grid`` (members), ``batch`` (the vmapped chunk and member status), ``checks`` (each
member's checks before integration), ``devices``
(chunks to devices and processes), ``spec`` (the study spec and its hash), ``store`` (part files
and the assembled store), ``workers`` (summary processes), ``study`` (plan, estimate, run,
assemble), ``plots``, ``command`` (the CLI), ``phases`` (flat-spot and unbalance phases as a
studied uncertainty: random draws and their envelope, behind ``jaxtaxi envelope``).
"""

from ..lazy import exports

_EXPORTS = {
    "STATUS": "batch",
    "batched_solve": "batch",
    "Layout": "devices",
    "Grid": "grid",
    "Vary": "grid",
    "SweepResult": "speeds",
    "sweep_speeds": "speeds",
    "SweepPlan": "study",
    "plan_sweep": "study",
    "run_sweep": "study",
}
"""Public name -> the module that defines it (imported on first use, `jaxtaxi.lazy`)."""

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
