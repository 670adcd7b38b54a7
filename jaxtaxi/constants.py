"""Physical and numerical constants used across jaxtaxi (one definition each)."""

STANDARD_GRAVITY = 9.80665
"""Standard acceleration of gravity g_n [m/s^2] (ISO 80000-3); also the unit ``g``."""

MIN_SAMPLE_RATE = 256.0
"""Lowest output / record sample rate [Hz]: keeps the 80 Hz band's upper edge (89 Hz) and the
ISO 2631-1 Wk weighting's 100 Hz band limit below the Nyquist frequency."""

DEFAULT_OUTPUT_RATE = 1024.0
"""Default output sample rate of a run [Hz] (`jaxtaxi.simulate`, sweeps, the phase envelope and
every command's ``--output-rate``): two steps of the default fixed step (1/2048 s) per sample,
four times the `MIN_SAMPLE_RATE` the comfort bands need."""
