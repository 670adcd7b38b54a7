"""MkDocs hook: the studies as executed notebooks in ``docs/studies/`` before the build.

Each study (``studies/NAME.py``, a jupytext percent script) becomes ``docs/studies/NAME.ipynb``:
copied from ``$JAXTAXI_EXECUTED_NOTEBOOKS/NAME.ipynb`` where the slow tests left it executed
(`tests/test_studies.py`, as CI does), else executed here in smoke mode (``JAXTAXI_SMOKE=1``,
outputs in a temporary folder). ``docs/studies/`` is generated (git-ignored).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def on_pre_build(config, **kwargs) -> None:
    import jupytext
    import nbformat

    target = ROOT / "docs" / "studies"
    target.mkdir(exist_ok=True)
    executed = os.environ.get("JAXTAXI_EXECUTED_NOTEBOOKS")
    for study in sorted((ROOT / "studies").glob("*.py")):
        out = target / f"{study.stem}.ipynb"
        ready = Path(executed) / out.name if executed else None
        if ready is not None and ready.is_file():
            shutil.copyfile(ready, out)
            continue
        if out.is_file() and out.stat().st_mtime >= study.stat().st_mtime:
            continue  # executed by an earlier build of this checkout
        from nbclient import NotebookClient

        notebook = jupytext.read(study)
        with tempfile.TemporaryDirectory() as folder:
            env = {"JAXTAXI_SMOKE": "1", "JAXTAXI_STUDY_OUT": folder, "MPLBACKEND": "Agg"}
            saved = {k: os.environ.get(k) for k in env}
            os.environ.update(env)
            try:
                NotebookClient(notebook, timeout=1800, kernel_name="python3",
                               resources={"metadata": {"path": folder}}).execute()
            finally:
                for k, v in saved.items():
                    if v is None:
                        os.environ.pop(k, None)
                    else:
                        os.environ[k] = v
        nbformat.write(notebook, out)
