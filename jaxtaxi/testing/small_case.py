"""A small, cheap aircraft for the fit tests, studies and benchmarks: the example's airframe mass
and gears with single-spring tires (rounded flat spots: sharp edges under one spring make the
response depend on the solver step), struts without friction, three elastic modes given inline,
written as a case TOML (`write_small_case`)."""

from __future__ import annotations

import copy
import tomllib

import tomli_w

import jaxtaxi as jt

MODES = [
    # name, frequency [Hz], generalised mass [kg], (nose, main, pilot) z shapes
    ("fuselage 1st vertical bending", 5.7, 1500.0, (1.0, -0.40, 1.10)),
    ("engine/pylon vertical", 9.0, 700.0, (0.02, -0.01, 0.02)),
    ("fuselage 2nd vertical bending", 16.0, 900.0, (1.0, 0.30, 0.90)),
]


def small_case_raw(flat_spot_depth=0.010) -> dict:
    """The small aircraft's case as a TOML table (flat spots ``flat_spot_depth`` [m] deep)."""
    with open(jt.config.example_case_path(), "rb") as fh:
        raw = tomllib.load(fh)
    raw = copy.deepcopy(raw)
    modes = []
    for name, f, m, (nose, main, pilot) in MODES:
        modes.append({"name": name, "frequency": f, "damping": 0.05, "generalized_mass": m, "shape": {
            "nose_gear": [0.0, 0.0, nose], "main_gear_left": [0.0, 0.0, main], "main_gear_right": [0.0, 0.0, main],
            "pilot": [0.0, 0.0, pilot]}})
    raw["modes"] = {"mode": modes}
    for name, gear in raw["gears"].items():
        for key in ("seal_friction", "bearing_friction", "breakout_ratio"):  # the paper's struts: no friction
            gear["strut"].pop(key, None)
        tire = gear["tire"]
        tire["n_springs"] = 1
        tire["spring_stiffness"] = 0.8e6 if name == "nose" else 1.2e6
        tire["spring_damping"] = 300.0
        tire["flat_spot_depth"] = flat_spot_depth
        tire.pop("spring_spacing", None)
    return raw


def write_small_case(path, **kw):
    """Write the small aircraft's case (`small_case_raw` with ``kw``) to ``path``; return it loaded."""
    path.write_text(tomli_w.dumps(small_case_raw(**kw)))
    return jt.load_case(path)
