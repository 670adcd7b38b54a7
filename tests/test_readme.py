"""The README is a user's guide that stays true: at most 300 lines, every Python block runs
verbatim, every ``jaxtaxi`` command of its shell blocks runs (from a folder outside the
checkout), the notebook command makes a notebook, and every other shell line names extras,
files and tools that exist.

The set-up line's ``jaxtaxi demo`` is `tests/test_cli.py`'s demo test, ``python -m pytest`` is
what `.ci/run` calls, the studies run in `tests/test_studies.py` and ``mkdocs build --strict``
in CI."""

import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"```(\w+)\n(.*?)```", README, re.S)


def _shell_lines() -> list[str]:
    return [line.split("  #")[0].strip() for lang, body in BLOCKS if lang == "bash" for line in body.splitlines() if line.strip()]


def test_the_readme_is_a_short_guide_with_its_blocks_tagged():
    assert README.count("\n") <= 300
    assert {lang for lang, _ in BLOCKS} <= {"bash", "python"} and BLOCKS
    for link in re.findall(r"\]\(([^)#]+)\)", README):  # every relative link names a file of the checkout
        assert link.startswith("http") or (ROOT / link).is_file(), link


def test_every_shell_line_names_what_exists():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    ci = (ROOT / ".ci" / "run").read_text()
    for line in _shell_lines():
        for extra in re.findall(r'pip install -e "\.\[([\w,]+)\]"', line):
            assert set(extra.split(",")) <= set(extras), line
        for path in re.findall(r"\b(studies/\w+\.py)\b", line):
            assert (ROOT / path).is_file(), line
        if "pytest" in line:
            assert "python -m pytest -n 2" in line and "python -m pytest -n 2\n" in ci, line
        if "mkdocs build" in line:
            assert "mkdocs build --strict" in ci and (ROOT / "mkdocs.yml").is_file(), line


def test_the_notebook_command_makes_a_notebook_of_a_study(tmp_path):
    pytest.importorskip("jupytext", reason="the docs extra is not installed (pip install -e '.[docs]')")
    lines = [line for line in _shell_lines() if line.startswith("jupytext ")]
    assert lines
    for line in lines:
        argv = shlex.split(line)
        study = next(a for a in argv if a.startswith("studies/"))
        (tmp_path / "studies").mkdir(exist_ok=True)
        (tmp_path / study).write_text((ROOT / study).read_text())
        done = subprocess.run([sys.executable, "-m", "jupytext", *argv[1:]], cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        assert (tmp_path / study).with_suffix(".ipynb").is_file()


@pytest.mark.slow  # the quick start's runs: about 1 min on 2 cores
def test_the_quick_start_commands_run_from_a_folder_outside_the_checkout(tmp_path):
    commands = [line for line in _shell_lines() if line.startswith("jaxtaxi ")]
    assert commands and commands[0].startswith("jaxtaxi examples --copy")
    for line in commands:
        argv = shlex.split(line)
        done = subprocess.run([sys.executable, "-m", "jaxtaxi.cli", *argv[1:]], cwd=tmp_path, capture_output=True, text=True,
                              timeout=900, env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
        assert done.returncode == 0, (line, done.stderr[-3000:])
        assert "Traceback" not in done.stderr


@pytest.mark.slow  # compiles a run, a sweep and a gradient: about 1 min on 2 cores
def test_the_python_example_runs_verbatim(tmp_path):
    blocks = [body for lang, body in BLOCKS if lang == "python"]
    assert blocks
    for body in blocks:
        done = subprocess.run([sys.executable, "-c", body], cwd=tmp_path, capture_output=True, text=True, timeout=900,
                              env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
        assert done.returncode == 0, done.stderr[-3000:]
