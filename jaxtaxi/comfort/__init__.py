"""Comfort at the pilot seat: exact ANSI S3.18-1979 band check, ISO 2631-1:1997 metrics and a
differentiable JAX surrogate.

- :func:`check_comfort` (numpy/scipy): one-third-octave bands → rainflow → exposure time → boundaries.
- :func:`make_surrogate`, :func:`band_rms`, :func:`comfort_cost` (JAX): smooth band rms and cost.
"""

from jaxtaxi.comfort.ansi import BOUNDARIES, allowed_time, limit_level, load_az_table
from jaxtaxi.comfort.bands import FilterBank, design_filter_bank, third_octave_bands
from jaxtaxi.comfort.check import check_comfort, check_record
from jaxtaxi.comfort.iso2631 import Iso2631Metrics, iso2631_metrics, wk_response
from jaxtaxi.comfort.rainflow_count import Cycles, count_cycles
from jaxtaxi.comfort.record import Record, make_record
from jaxtaxi.comfort.report import BandResult, ComfortReport
from jaxtaxi.comfort.surrogate import SurrogateBank, band_rms, comfort_cost, make_surrogate

__all__ = [
    "BOUNDARIES",
    "BandResult",
    "ComfortReport",
    "Cycles",
    "FilterBank",
    "Iso2631Metrics",
    "Record",
    "SurrogateBank",
    "allowed_time",
    "band_rms",
    "check_comfort",
    "check_record",
    "comfort_cost",
    "count_cycles",
    "design_filter_bank",
    "iso2631_metrics",
    "limit_level",
    "load_az_table",
    "make_record",
    "make_surrogate",
    "third_octave_bands",
    "wk_response",
]
