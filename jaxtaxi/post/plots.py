"""Matplotlib figures of a run: pilot acceleration time history and spectrogram.

Pure functions: they take arrays and return a `matplotlib.figure.Figure`; saving is the
caller's business (`save_figure` writes atomically).
"""

from __future__ import annotations

import io

import numpy as np

from ..atomic import atomic_write_bytes
from ..constants import STANDARD_GRAVITY as G


def _figure(**kw):
    from matplotlib.figure import Figure

    return Figure(**kw)


def time_history(time, pilot_az, speed=None, title: str = "Pilot vertical acceleration"):
    """Pilot a_z [g] against time, with the ground speed on a second axis when it varies."""
    fig = _figure(figsize=(9, 4), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(time, np.asarray(pilot_az) / G, lw=0.6, color="tab:blue")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("pilot $a_z$ [g]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if speed is not None and np.ptp(speed) > 1e-9:
        ax2 = ax.twinx()
        ax2.plot(time, speed, color="tab:red", lw=1.2)
        ax2.set_ylabel("ground speed [m/s]", color="tab:red")
    return fig


def spectrogram(time, pilot_az, speed=None, max_frequency: float = 40.0, window_seconds: float = 2.0):
    """Spectrogram of pilot a_z [dB re 1 g^2/Hz] up to ``max_frequency`` [Hz], 2 s Hann windows."""
    from scipy.signal import spectrogram as _spec

    fs = 1.0 / (time[1] - time[0])
    nper = int(min(len(time), round(window_seconds * fs)))
    f, t, sxx = _spec(np.asarray(pilot_az) / G, fs=fs, nperseg=nper, noverlap=nper * 3 // 4)
    keep = f <= max_frequency
    fig = _figure(figsize=(9, 4), layout="constrained")
    ax = fig.add_subplot()
    floor = sxx[keep].max() * 1e-8 if sxx[keep].max() > 0 else 1.0
    mesh = ax.pcolormesh(t + time[0], f[keep], 10 * np.log10(np.maximum(sxx[keep], floor)), shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="PSD [dB re 1 g$^2$/Hz]")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Pilot $a_z$ spectrogram")
    if speed is not None and np.ptp(speed) > 1e-9:
        ax2 = ax.twinx()
        ax2.plot(time, speed, color="white", lw=1.0)
        ax2.set_ylabel("ground speed [m/s]")
    return fig


def save_figure(fig, path, dpi: int = 120) -> None:
    """Save a figure as PNG atomically."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    atomic_write_bytes(path, buffer.getvalue())


def show_figure(path) -> None:
    """Show the saved figure ``path`` inline when running in a Jupyter kernel (a study opened as
    a notebook); nothing otherwise (a study run as a script)."""
    import sys

    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    if shell is None or "IPKernelApp" not in shell.config:
        return
    from IPython.display import Image, display

    display(Image(filename=str(path)))
