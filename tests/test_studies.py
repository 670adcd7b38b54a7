"""Every study runs end to end in smoke mode and writes what it promises: executed as a notebook
(jupytext opens the percent script, nbclient runs it top to bottom in a fresh kernel, as a user
opening it in Jupyter would), or as a script where the docs extra is not installed."""

import json
import os
import runpy
from pathlib import Path

import pytest

from jaxtaxi.results import read_run

STUDIES = sorted((Path(__file__).resolve().parents[1] / "studies").glob("*.py"))


def _check_paper_reproduction(out: Path) -> None:
    """The results files of both simulations and the JSON summary of the paper's claims."""
    report = json.loads((out / "paper_reproduction.json").read_text())
    for tag in ("sim1", "sim2"):
        run = read_run(out / f"paper_{tag}.npz")
        assert {"pilot_az", "tire_force_z", "strut_stroke"} <= set(run.channels)
        summary = report["simulations"][tag]
        assert run.meta["summary"]["peak_pilot_az_g"] == summary["peak_pilot_az_g"]
        for key in ("peak_pilot_az_g", "rms_pilot_az_g", "dominant_frequency_hz", "bands_exceeded", "events"):
            assert key in summary, key
        assert set(summary["bands_exceeded"]) == {"FDP", "EL", "RC"}
        assert set(summary["events"]["lift_off_fraction"]) == {"nose", "main_left", "main_right"}
        assert "bottoming" in summary["events"] and "top_out" in summary["events"]
    assert len(report["claims"]) >= 4 and all(isinstance(c["reproduced"], bool) for c in report["claims"])
    assert 5.6 < report["aircraft"]["fuselage_mode_on_gears_Hz"] < 6.0
    assert (out / "paper_fig7_8.png").exists()
    assert (out / "paper_sim1_ansi_frequency.png").exists() and (out / "paper_sim2_ansi_frequency.png").exists()


def _check_sensitivity_study(out: Path) -> None:
    """Both measures' maps and tornados, and each reverse-mode sensitivity within 2 % of its
    central finite difference."""
    report = json.loads((out / "sensitivity_study.json").read_text())
    assert set(report["measures"]) == {"comfort cost", "6.3 Hz band rms"}
    for name, check in report["finite_difference_checks"].items():
        assert check["relative_difference"] < 0.02, (name, check)
        assert abs(check["reverse_mode"]) > 1e-3, (name, check)  # a variable that matters, not a zero against a zero
    assert (out / "sensitivity_map.png").exists() and (out / "sensitivity_tornado.png").exists()


CHECKS = {"paper_reproduction": _check_paper_reproduction, "sensitivity_study": _check_sensitivity_study}


def _run_as_notebook(path: Path, folder: Path) -> None:
    """Execute the study ``path`` as a notebook in a kernel started in ``folder`` (not the
    studies' folder: a notebook must not depend on where it lies); the executed notebook is
    kept in ``$JAXTAXI_EXECUTED_NOTEBOOKS`` where set, for the documentation site
    (docs/hooks/studies.py)."""
    import jupytext
    import nbformat
    from nbclient import NotebookClient

    notebook = jupytext.read(path)
    NotebookClient(notebook, timeout=1200, kernel_name="python3", resources={"metadata": {"path": str(folder)}}).execute()
    keep = os.environ.get("JAXTAXI_EXECUTED_NOTEBOOKS")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        nbformat.write(notebook, Path(keep) / f"{path.stem}.ipynb")


@pytest.mark.slow
@pytest.mark.parametrize("path", STUDIES, ids=[p.stem for p in STUDIES])
def test_study_runs_in_smoke_mode(path, tmp_path, monkeypatch):
    monkeypatch.setenv("JAXTAXI_SMOKE", "1")
    monkeypatch.setenv("JAXTAXI_STUDY_OUT", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(path.parents[1]), os.environ.get("PYTHONPATH")])))
    try:
        import jupytext  # noqa: F401
        import nbclient  # noqa: F401
    except ImportError:
        runpy.run_path(str(path), run_name="__main__")  # without the docs extra: as a script
    else:
        _run_as_notebook(path, tmp_path)
    assert any(tmp_path.glob("*.png"))
    if path.stem in CHECKS:
        CHECKS[path.stem](tmp_path)
