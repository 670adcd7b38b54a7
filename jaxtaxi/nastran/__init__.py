"""Nastran airframes: BDF stick/FE models to FE matrices and modal bases, SOL 103 results from
OP2/f06 (numpy/scipy/pyNastran; no JAX).

Typical use::

    fe = read_fe_model("data/gbj18.bdf")
    basis = craig_bampton(fe, [fe.stations[g] for g in ("nose_gear", "main_gear_left", "main_gear_right")])
    shapes = basis.station_shapes({"pilot": fe.stations["pilot"]})   # (1, 3, n_modes), basic frame

    run = read_sol103("run.op2", "run.f06", "run.bdf")   # any model's own SOL 103 results
    airframe = jaxtaxi.nastran.airframe.airframe_from_sol103(run, 0.02, stations={"pilot": 1234}, units="mm-t-s")
"""
from ..lazy import exports

_EXPORTS = {
    "FEModel": "bdf",
    "read_fe_model": "bdf",
    "NastranInputError": "errors",
    "EigenvalueTable": "f06",
    "read_f06_eigenvalues": "f06",
    "EigenRequest": "methods",
    "ModalModel": "modes",
    "craig_bampton": "modes",
    "fe_shapes": "modes",
    "normal_modes": "modes",
    "static_solution": "modes",
    "Op2Results": "results",
    "read_op2": "results",
    "Sol103Results": "sol103",
    "modal_model": "sol103",
    "read_sol103": "sol103",
}
"""Public name -> the module that defines it (imported on first use, `jaxtaxi.lazy`)."""

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
