"""Bad input: clear ComfortErrors (ParameterErrors) naming the field, the value and the valid range."""

import re

import numpy as np
import pytest

from jaxtaxi.comfort.bands import design_filter_bank
from jaxtaxi.comfort.check import check_comfort
from jaxtaxi.comfort.errors import ComfortError
from jaxtaxi.comfort.record import make_record
from jaxtaxi.comfort.surrogate import make_surrogate
from jaxtaxi.constants import STANDARD_GRAVITY
from jaxtaxi.errors import ParameterError


def _record(duration=40.0, fs=512.0):
    t = np.arange(int(duration * fs)) / fs
    return t, 0.2 * np.sin(2 * np.pi * 6.3 * t)


def test_sample_rate_below_256_hz():
    t, x = _record(fs=200.0)
    with pytest.raises(ComfortError, match=r"sample rate fs \[Hz\] = 200.0 is invalid: expected >= 256 Hz"):
        check_comfort(t, x)
    with pytest.raises(ComfortError, match=r"fs \[Hz\] = 100.0 is invalid"):
        make_surrogate(4000, 100.0)
    with pytest.raises(ComfortError, match=r"n_samples = 1 is invalid: expected >= 2"):
        make_surrogate(1, 512.0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_samples(bad):
    t, x = _record()
    x[100] = bad
    with pytest.raises(ComfortError, match=r"acceleration\[100\] = -?(nan|inf) is invalid.*acceleration has 1 non-finite sample"):
        check_comfort(t, x)
    t, x = _record()
    t[5] = bad
    with pytest.raises(ComfortError, match=r"time\[5\] = .*time has 1 non-finite"):
        check_comfort(t, x)


def test_record_too_short_for_the_lowest_band_says_what_is_needed():
    fs = 512.0
    needed = design_filter_bank(fs).required_duration
    assert 25.0 < needed < 40.0  # 1e-3 settling of the 1 Hz band (~21 s) + 10 periods
    t, x = _record(duration=10.0, fs=fs)
    with pytest.raises(ComfortError, match=r"record duration \[s\] = 10.0 is invalid.*for the lowest \(1 Hz\) band") as err:
        check_comfort(t, x)
    assert f"expected >= {needed:.1f} s" in str(err.value)
    t, x = _record(duration=np.ceil(needed), fs=fs)
    check_comfort(t, x)


def test_non_uniform_and_non_increasing_time():
    t, x = _record()
    jitter = t.copy()
    jitter[1000:] += 0.01 / 512.0  # one step 1 % long
    with pytest.raises(ComfortError, match=r"time step time\[1000\]-time\[999\] \[s\] = .*uniform sampling; it differs by 0.01"):
        check_comfort(jitter, x)
    back = t.copy()
    back[50] = back[49]
    with pytest.raises(ComfortError, match=r"time\[50\] \[s\] = .* > time\[49\] = .*strictly increasing"):
        check_comfort(back, x)


def test_units_flag():
    t, x = _record()
    with pytest.raises(ParameterError, match=re.escape("units = 'm/s^2' is invalid: expected one of ['g', 'm/s2']")):
        check_comfort(t, x, units="m/s^2")
    in_g = make_record(t, x / STANDARD_GRAVITY, units="g")
    np.testing.assert_allclose(in_g.accel, make_record(t, x, units="m/s2").accel, rtol=1e-15)


def test_shapes():
    t, x = _record()
    with pytest.raises(ComfortError, match=r"acceleration.size = 20479 is invalid: expected 20480, the number of time samples"):
        check_comfort(t, x[:-1])
    with pytest.raises(ComfortError, match=r"acceleration.shape = \(2, 20480\) is invalid: expected \(n,\): a 1-D array"):
        check_comfort(t, np.stack([x, x]))
