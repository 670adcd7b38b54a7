"""Parameter leaves: every tunable float becomes a strongly typed float array.

Python floats would turn into weakly typed arrays, and mixing weak and strong leaves makes
`jax.jit` retrace; converting every leaf to the default float dtype (float64 once
``jax_enable_x64`` is on) keeps one compilation for all parameter values.
"""

import equinox as eqx
import jax.numpy as jnp


def as_float(value):
    """``value`` as an array of JAX's default float dtype (never weakly typed)."""
    return jnp.asarray(value, dtype=jnp.result_type(float))


def float_field(**kwargs):
    """An `equinox.field` whose value is converted with `as_float`."""
    return eqx.field(converter=as_float, **kwargs)
