"""The strict test configuration is live: no silent rank or dtype promotion, warnings are
errors, and jaxtyping's runtime type checks wrap the package (``addopts`` in pyproject.toml)."""

import warnings

import jax.numpy as jnp
import pytest
from jax.dtypes import TypePromotionError


def test_rank_and_dtype_promotion_raise():
    with pytest.raises(ValueError, match="rank_promotion"):
        jnp.ones(3) + jnp.ones((2, 3))
    with pytest.raises(TypePromotionError):
        jnp.arange(3) + jnp.ones(3)


def test_warnings_are_errors():
    with pytest.raises(UserWarning):
        warnings.warn("any warning", UserWarning)


def test_package_functions_are_type_checked(request):
    if not request.config.getoption("jaxtyping_packages"):
        pytest.skip("jaxtyping's runtime checks are off: --jaxtyping-packages empty")
    from jaxtyping import TypeCheckError

    from jaxtaxi.comfort.ansi import boundary_factor

    # unchecked, the int would reach the function and fail its own lookup with a ComfortError
    with pytest.raises(TypeCheckError, match="boundary_factor"):
        boundary_factor(3)  # type: ignore[arg-type]
