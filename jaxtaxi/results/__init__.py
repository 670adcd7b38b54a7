"""Results files: one run in ``.npz``, ``.mat`` (Matlab), ``.nc`` (NetCDF4) or ``.csv``.

`Run` is the layout every format shares (`jaxtaxi.results.run`); `write_run` / `read_run`
pick the format by extension; `to_dataset` gives the xarray form a sweep store extends.
"""
from ..lazy import exports

_EXPORTS = {
    "ResultsFileError": "errors",
    "FORMATS": "formats",
    "format_of": "formats",
    "read_run": "formats",
    "read_store": "formats",
    "write_run": "formats",
    "to_dataset": "netcdf",
    "MemberAxis": "run",
    "Run": "run",
    "simulated_run": "run",
}
"""Public name -> the module that defines it (imported on first use, `jaxtaxi.lazy`)."""

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
