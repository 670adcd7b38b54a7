"""Physical sanity of a model at set-up, before any integration (`jaxtaxi.solver.integrate.simulate`
runs them; sweeps may call them once per model).

A model can be valid field by field and still be physically wrong as a whole: a strut gas
pressure in kPa where Pa was meant leaves the aircraft sitting on the bottoming stops, a
spring stiffness in N/mm read as N/m squashes the tires flat. Such a model integrates without
complaint and gives wrong numbers, so it is refused here, with the figures and the likely
cause. What the user may mean (a flat spot deeper than the static tire deflection, as in the
paper; a strut preloaded above its static load) is a `JaxtaxiWarning`.

- `check_gear_loads` (closed form, before the equilibrium): the hand-balance strut loads must
  be positive (the CG inside the gear polygon) and within what each strut's gas can carry
  between full extension and full stroke; flat spots must be shallower than `MAX_FLAT_SPOT_FRACTION`
  of the radius.
  Each tire, taken round under its share of that load, must deflect less than
  `MAX_TIRE_DEFLECTION_FRACTION` of its radius; flat spots deeper than that static deflection
  are warned about.
- `check_static_state` (the solved equilibrium): every strut inside its stroke.
- `check_equilibrium` (when the solve's residual is above its absolute tolerance): each
  equation's residual relative to the forces acting in it.
"""

from __future__ import annotations

import warnings

import equinox as eqx
import jax
import numpy as np
from jaxtyping import ArrayLike

from ..errors import FlatSpotWarning, JaxtaxiWarning, ParameterError, SimulationError
from ..physics.statics import static_strut_loads, static_tire_deflections, static_wheel_loads

MAX_TIRE_DEFLECTION_FRACTION = 0.25
"""Largest static tire deflection as a fraction of the unloaded radius. Aircraft tires are
rated at about a third of their section height (roughly 10-15 % of the radius) and bottom on
the rim well before a quarter of the radius."""

MIN_TIRE_DEFLECTION_FRACTION = 0.002
"""Smallest static tire deflection as a fraction of the unloaded radius (0.6 mm on a 0.3 m
tire). Rated at about 10-15 % of the radius, a tire under even a tenth of its rating deflects
several times this much; less means a stiffness orders of magnitude too high (a unit error),
which also leaves the static equilibrium ill-conditioned and the contact unresolved."""

MAX_FLAT_SPOT_FRACTION = 0.25
"""Deepest flat spot as a fraction of the radius: deeper cuts would reach the rim (flat spots
from locked-wheel skids are millimetres to a few centimetres deep)."""


def _gear_field(model, k: int, leaf: str) -> str:
    return f"gears.{model.gear_names[k]}.{leaf}"


def check_gear_loads(model) -> np.ndarray:
    """Refuse a model whose struts cannot carry their static share of the weight (see the
    module docstring); returns the static strut loads [N], shape (n_gears,)."""
    loads = np.asarray(static_strut_loads(model), dtype=float)
    struts = model.gears.strut
    full = np.asarray(_full_stroke_forces(struts), dtype=float)
    preload = np.asarray(struts.preload, dtype=float)
    pressure = np.asarray(struts.extended_pressure, dtype=float)
    tires = model.gears.tires
    depth = np.asarray(tires.flat_spot_depth, float).reshape(model.n_gears, -1)
    radius = np.asarray(tires.radius, float).reshape(model.n_gears, -1)
    wheel_load = (loads + np.asarray(model.gears.axle_mass, float) * float(model.gravity)) / radius.shape[1]
    for k in np.flatnonzero(~(loads > 0))[:1]:
        raise ParameterError(
            f"gears.{model.gear_names[k]} static load [N]", float(loads[k]),
            "> 0: the airframe CG (the origin of the body axes) must lie inside the polygon of the gear "
            "attachments; check the station coordinates (x forward, y starboard)",
        )
    for k in range(model.n_gears):
        if not loads[k] <= full[k]:
            need = pressure[k] * loads[k] / full[k]
            raise ParameterError(
                _gear_field(model, k, "strut.extended_pressure"), float(pressure[k]),
                f">= about {need:.3g} Pa: the static load {loads[k] / 1e3:.4g} kN exceeds the gas force at full stroke "
                f"{full[k] / 1e3:.4g} kN, so the strut would sit on its bottoming stop. Pressure in kPa or bar instead "
                "of Pa? (or pneumatic_area, extended_volume, stroke in the wrong units)",
            )
        if preload[k] > loads[k]:
            warnings.warn(
                f"gears.{model.gear_names[k]}: the strut preload {preload[k] / 1e3:.4g} kN (extended_pressure x "
                f"pneumatic_area) exceeds its static load {loads[k] / 1e3:.4g} kN: it stays fully extended at rest, "
                "on its top stop, and passes small bumps on rigidly",
                JaxtaxiWarning, stacklevel=3,
            )
        deep = depth[k] > MAX_FLAT_SPOT_FRACTION * radius[k]
        if deep.any():
            w = int(np.argmax(deep))
            raise ParameterError(
                _gear_field(model, k, "tire.flat_spot_depth") + f" (wheel {w + 1})", float(depth[k, w]),
                f"<= {MAX_FLAT_SPOT_FRACTION * radius[k, w]:.4g} m ({MAX_FLAT_SPOT_FRACTION:.0%} of the radius "
                f"{radius[k, w]:g} m; deeper would cut into the rim). Millimetres given as metres?",
            )
    deflection = np.asarray(static_tire_deflections(tires, static_wheel_loads(model)), float)
    stiffness = np.asarray(tires.spring_stiffness, float).reshape(model.n_gears, -1)
    for k in range(model.n_gears):
        for w in range(radius.shape[1]):
            if deflection[k, w] > MAX_TIRE_DEFLECTION_FRACTION * radius[k, w]:
                shown = "more than its radius" if not np.isfinite(deflection[k, w]) else (
                    f"{deflection[k, w] * 1e3:.4g} mm, {deflection[k, w] / radius[k, w]:.0%} of its radius")
                raise ParameterError(
                    _gear_field(model, k, "tire.spring_stiffness") + f" (wheel {w + 1})", float(stiffness[k, w]),
                    f"a stiffness that carries the static load {wheel_load[k] / 1e3:.4g} kN per wheel: the tire would deflect "
                    f"{shown} at rest (at most {MAX_TIRE_DEFLECTION_FRACTION:.0%}; beyond it bottoms on the rim). N/m "
                    "per radial spring expected (N/mm given? or the load of the wrong gear?)",
                )
            if deflection[k, w] < MIN_TIRE_DEFLECTION_FRACTION * radius[k, w]:
                raise ParameterError(
                    _gear_field(model, k, "tire.spring_stiffness") + f" (wheel {w + 1})", float(stiffness[k, w]),
                    f"a stiffness under which the static load {wheel_load[k] / 1e3:.4g} kN per wheel deflects the tire "
                    f"at least {MIN_TIRE_DEFLECTION_FRACTION:.1%} of its radius ({MIN_TIRE_DEFLECTION_FRACTION * radius[k, w] * 1e3:.3g} mm); "
                    f"this one deflects {deflection[k, w] * 1e3:.3g} mm, orders of magnitude stiffer than an aircraft "
                    "tire (rated near 10-15 % of its radius). N/m per radial spring expected: a unit or exponent error?",
                )
        flat = depth[k] > deflection[k]
        if flat.any():
            w = int(np.argmax(flat))
            warnings.warn(
                f"gears.{model.gear_names[k]}: the {depth[k, w] * 1e3:.3g} mm flat spot is deeper than the static tire "
                f"deflection {deflection[k, w] * 1e3:.3g} mm: the tire unloads completely once per revolution "
                "(the paper's depths do this; flat spots of real tires are a few millimetres)",
                FlatSpotWarning, stacklevel=3,
            )
    return loads


@eqx.filter_jit
def _full_stroke_forces(struts):
    """Gas force [N] of every strut at full stroke (struts with a leading gear axis)."""
    from ..physics.strut import pneumatic_force_at_stroke

    return jax.vmap(pneumatic_force_at_stroke)(struts, struts.stroke)


@eqx.filter_jit
def _static_strokes(model, state):
    """Strut strokes [m] (n_gears,) in ``state``."""
    from ..physics.model import attachment_motion

    return attachment_motion(model, state)[3][0]


def check_static_state(model, state) -> None:
    """Refuse a static equilibrium ``state`` (a `TaxiState`) with a strut beyond its stroke."""
    strokes = np.asarray(_static_strokes(model, state), dtype=float)
    full = np.asarray(model.gears.strut.stroke, dtype=float)
    for k in range(model.n_gears):
        if strokes[k] > full[k]:
            raise ParameterError(
                f"gears.{model.gear_names[k]} static stroke [m]", float(strokes[k]),
                f"[0, {full[k]:g}] m (the stroke): at rest the strut sits on its bottoming stop; check the gas pressure "
                f"(Pa), areas (m^2) and volume (m^3) of gears.{model.gear_names[k]}.strut",
            )


EQUILIBRIUM_RTOL = 1e-10
"""Largest residual acceleration of the static equilibrium relative to the largest term of its
own equation (the gear, tire, gravity and elastic forces acting there)."""


def check_equilibrium(model, runway, state, start_distance: ArrayLike = 0.0) -> None:
    """Refuse a static equilibrium ``state`` whose residual accelerations are not small
    relative to the forces in each equation (`EQUILIBRIUM_RTOL`): the time-derivative
    equations of `jaxtaxi.physics.model.evaluate` at rest, term by term. The message names the worst
    equation and its likely cause."""
    from ..physics.model import TaxiState, attachment_motion, evaluate, tire_forces
    from .equilibrium import at_rest

    rest = at_rest(start_distance)
    derivative, _ = evaluate(0.0, state, model, runway, rest)
    _, _, f_att, _ = attachment_motion(model, state)
    fx, fz = (np.asarray(f, float) for f in tire_forces(0.0, state, model, runway, rest))
    f_att = np.asarray(f_att, float)
    phi = np.abs(np.asarray(model.attachment_shapes(), float))  # (gear, [x, z], mode)
    omega2 = np.asarray(model.airframe.omega(), float) ** 2
    gravity = np.abs(np.asarray(model.airframe.gravity_force(model.gravity), float))
    m_u, g = np.asarray(model.gears.axle_mass, float), float(model.gravity)
    scale_q = np.einsum("gcm,gc->m", phi, np.abs(f_att)) + gravity + omega2 * np.abs(np.asarray(state.q, float))
    scale_z = (np.abs(fz).sum(axis=1) + np.abs(f_att[:, 1])) / m_u + g
    scale_x = (np.abs(fx).sum(axis=1) + np.abs(f_att[:, 0])) / m_u
    residual = np.concatenate([np.asarray(derivative.q_rate, float), np.asarray(derivative.axle_z_rate, float),
                               np.asarray(derivative.axle_x_rate, float)])
    scale = np.concatenate([scale_q, scale_z, scale_x])
    relative = np.abs(residual) / np.where(scale > 0, scale, 1.0)
    worst = int(np.argmax(np.where(np.isfinite(relative), relative, np.inf)))
    if np.all(np.isfinite(relative)) and relative[worst] <= EQUILIBRIUM_RTOL:
        return
    labels = TaxiState.labels(model)
    names = [labels[i] for i in range(model.airframe.n_modes, 2 * model.airframe.n_modes)]
    names += [labels[i] for i in range(2 * model.airframe.n_modes + model.n_gears, 2 * model.airframe.n_modes + 2 * model.n_gears)]
    names += [labels[i] for i in range(2 * model.airframe.n_modes + 3 * model.n_gears, 2 * model.airframe.n_modes + 4 * model.n_gears)]
    lifted = [model.gear_names[k] for k in range(model.n_gears) if not np.any(fz[k] > 0)]
    if lifted:
        cause = f"the {', '.join(lifted)} tires carry no load: check the gear stations' z and the tire radii"
    elif not np.isfinite(relative[worst]):
        cause = "a force is not finite at rest: check the parameters of the struts and tires for extreme values"
    else:
        cause = ("the Newton solve stopped short of equilibrium: an input with extreme magnitudes (a mode far stiffer "
                 "than the gears, a stop engaged at rest)?")
    raise SimulationError(
        f"static equilibrium not found at the start of the run: the residual acceleration of {names[worst]} is "
        f"{residual[worst]:.3g}, {relative[worst]:.3g} of the forces in its equation ({scale[worst]:.3g} per unit mass; "
        f"at most {EQUILIBRIUM_RTOL:g}); {cause}"
    )
