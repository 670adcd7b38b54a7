"""Every study script runs end to end in smoke mode."""

import runpy
from pathlib import Path

import pytest

STUDIES = sorted((Path(__file__).resolve().parents[1] / "studies").glob("*.py"))


@pytest.mark.slow
@pytest.mark.parametrize("path", STUDIES, ids=[p.stem for p in STUDIES])
def test_study_runs_in_smoke_mode(path, tmp_path, monkeypatch):
    monkeypatch.setenv("JAXTAXI_SMOKE", "1")
    monkeypatch.setenv("JAXTAXI_STUDY_OUT", str(tmp_path))
    runpy.run_path(str(path), run_name="__main__")
    assert any(tmp_path.glob("*.png"))
