"""Comfort at the pilot seat: exact ANSI S3.18-1979 band check, ISO 2631-1:1997 metrics and a
differentiable JAX surrogate.

- `check_comfort` (numpy/scipy): one-third-octave bands → rainflow → exposure time → boundaries,
  margins as level ratios in dB; "discomfort" = above the reduced-comfort boundary unless another
  is chosen.
- `make_surrogate`, `band_rms`, `comfort_cost` (JAX): smooth band rms and cost.
"""
from ..lazy import exports

_EXPORTS = {
    "BOUNDARIES": "ansi",
    "DISCOMFORT_BOUNDARY": "ansi",
    "level_margin": "ansi",
    "limit_level": "ansi",
    "load_az_table": "ansi",
    "FilterBank": "bands",
    "design_filter_bank": "bands",
    "third_octave_bands": "bands",
    "GATE_DB": "check",
    "check_comfort": "check",
    "check_record": "check",
    "cycle_durations": "check",
    "ComfortError": "errors",
    "Iso2631Metrics": "iso2631",
    "iso2631_metrics": "iso2631",
    "wk_response": "iso2631",
    "Cycles": "rainflow_count",
    "count_cycles": "rainflow_count",
    "Record": "record",
    "make_record": "record",
    "BandResult": "report",
    "ComfortReport": "report",
    "SurrogateBank": "surrogate",
    "band_rms": "surrogate",
    "comfort_cost": "surrogate",
    "make_surrogate": "surrogate",
}
"""Public name -> the module that defines it (imported on first use, `jaxtaxi.lazy`)."""

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
