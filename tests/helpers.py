"""Shared builders for the tests: the example case and small variants of it."""

from __future__ import annotations

import functools

import equinox as eqx
import jax.numpy as jnp

import jaxtaxi as jt
from jaxtaxi.testing.variants import without_friction

G = jt.STANDARD_GRAVITY


@functools.cache
def example_case():
    return jt.load_case(jt.config.example_case_path())


def example_model():
    return example_case().model


def set_leaf(model, where, value):
    """Replace a (possibly stacked) leaf; ``value`` is broadcast to the leaf's shape."""
    leaf = where(model)
    return eqx.tree_at(where, model, jnp.broadcast_to(jnp.asarray(value, dtype=leaf.dtype), leaf.shape))


def undamped(model):
    """``model`` with every damper off: modal, tire, leg, stop and orifice damping and friction."""
    model = set_leaf(without_friction(model), lambda m: m.airframe.elastic_damping, 0.0)
    for where in (lambda m: m.gears.tires.spring_damping, lambda m: m.gears.leg.damping,
                  lambda m: m.gears.strut.stop_damping):
        model = set_leaf(model, where, 0.0)
    return set_leaf(model, lambda m: m.gears.strut.oil_density, 1e-30)  # no orifice damping


def smooth_model(model=None):
    """The example aircraft with round tires and no unbalance."""
    model = example_model() if model is None else model
    model = set_leaf(model, lambda m: m.gears.tires.flat_spot_depth, 0.0)
    model = set_leaf(model, lambda m: m.gears.tires.flat_spot_fillet_radius, 0.0)
    return set_leaf(model, lambda m: m.gears.tires.unbalance, 0.0)


def flat_runway(model, maneuver, margin=1.0):
    return jt.Runway.flat_for(model, maneuver, margin)


def strut(**changes):
    base = dict(
        stroke=0.30,
        pneumatic_area=7.1e-3,
        hydraulic_area=7.1e-3,
        extended_pressure=2.75e6,
        extended_volume=2.32e-3,
        polytropic_exponent=1.1,
        oil_volume=3.0e-3,
        oil_bulk_modulus=1.5e9,
        oil_density=850.0,
        discharge_coefficient=0.8,
        orifice_area_compression=1.19e-4,
        orifice_area_extension=4.8e-5,
    )
    base.update(changes)
    return jt.Strut(**base)


def tire(**changes):
    base = dict(radius=0.515, rolling_radius=0.504, spring_stiffness=8.9e4, n_springs=51)
    base.update(changes)
    return jt.Tire(**base)


def rigid_single_spring_case(folder, modes: str = "# no elastic modes\n") -> str:
    """Write ``tiny.toml`` into ``folder``: the example gears on a rigid airframe (or the modes
    TOML text ``modes``) with single-spring round tires, stiffened to carry the same loads;
    quick to compile. Returns its path."""
    from pathlib import Path

    folder = Path(folder)
    text = jt.config.example_case_path().read_text().replace('file = "gbj18_modes.toml"', 'file = "tiny_modes.toml"')
    text = text.replace("n_springs = 51", "n_springs = 1")
    text = text.replace("spring_stiffness = 8.4e4", "spring_stiffness = 1.0e6").replace("spring_stiffness = 8.9e4", "spring_stiffness = 2.5e6")
    for key in ("flat_spot_depth", "flat_spot_fillet_radius"):
        text = "\n".join(f"{key} = 0.0" if line.startswith(key) else line for line in text.splitlines())
    (folder / "tiny_modes.toml").write_text(modes)
    (folder / "tiny.toml").write_text(text)
    return str(folder / "tiny.toml")


def replace_runway(case_text: str, body: str) -> str:
    """Case TOML ``case_text`` with its whole ``[runway]`` table replaced by ``[runway]`` + ``body``
    (the shipped cases name the typical preset there)."""
    import re

    new, n = re.subn(r"(?ms)^\[runway\][^\n]*\n.*?(?=^\[|\Z)", lambda _: "[runway]\n" + body.rstrip("\n") + "\n\n", case_text)
    assert n == 1, "no [runway] table"
    return new


def cli_error(capsys, args) -> str:
    """The error message of ``jaxtaxi ARGS --json``, which must be a clear error: exit 2, one
    JSON error object, no traceback and no internal error."""
    import json

    from jaxtaxi.cli import main

    code = main([*args, "--json"])
    captured = capsys.readouterr()
    assert code == 2, captured.err + captured.out
    assert "Traceback" not in captured.err and "internal error" not in captured.err
    return json.loads(captured.out)["error"]["message"]
