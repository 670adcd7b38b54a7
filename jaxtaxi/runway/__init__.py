"""Runways: the elevation surface the tires roll on, and where its profiles come from.

- `surface`: `Runway`, the elevation on a uniform grid with C1 cubic interpolation (one or two
  tracks), and grid operations (`grid`, `resample`, `remove_mean_slope`).
- `files`: measured profile CSVs with declared length units; `Profile` (tracks + provenance).
- `psd`: roughness PSDs (tables, power laws, ISO 8608), profile synthesis by random-phase
  sinusoids or inverse FFT, the Welch check.
- `presets`: the named runways (smooth, typical, rough, unpaved, ISO classes), each with its source.
- `events`: 1-cosine bumps and dips, steps and ramps added on top.
- `bump_index`: the Boeing bump-index straightedge scan.
- `plots`, `command`: figures and the ``jaxtaxi runway`` command.
"""
from ..lazy import exports

_EXPORTS = {
    "BumpScan": "bump_index",
    "bump_scan": "bump_index",
    "CosineBump": "events",
    "Ramp": "events",
    "Step": "events",
    "add_events": "events",
    "LENGTH_UNITS": "files",
    "Profile": "files",
    "SF28R_LAYOUT": "files",
    "read_profile": "files",
    "write_profile": "files",
    "PRESET_NAMES": "presets",
    "RUNWAY_PRESETS": "presets",
    "RunwayPreset": "presets",
    "runway_preset": "presets",
    "ISO8608_N0": "psd",
    "PSD": "psd",
    "ifft_profile": "psd",
    "iso8608": "psd",
    "iso8608_gd": "psd",
    "power_law": "psd",
    "psd_match": "psd",
    "read_psd_table": "psd",
    "sinusoid_profile": "psd",
    "table_psd": "psd",
    "welch_psd": "psd",
    "Runway": "surface",
    "grid": "surface",
    "remove_mean_slope": "surface",
    "resample": "surface",
}
"""Public name -> the module that defines it (imported on first use, `jaxtaxi.lazy`)."""

__getattr__, __dir__, __all__ = exports(__name__, _EXPORTS)
