"""Sweep stores are never trusted blindly: a damaged finished store is refused by name (rerun,
``--plot``, readers), a damaged or truncated part is named and computed again on resume (and
the store equals an undisturbed one's byte for byte), a second sweep on a store in use is
refused, and a file that is no store is left alone.

One small study: the example aircraft at 12 and 16 m/s, 0.5 s at 256 Hz, one member per chunk.
"""

import fcntl
import os
import shutil

import pytest
from helpers import cli_error

import jaxtaxi as jt
from jaxtaxi.errors import ParameterError
from jaxtaxi.results import read_store
from jaxtaxi.results.errors import ResultsFileError
from jaxtaxi.sweep import Grid, plan_sweep, run_sweep
from jaxtaxi.sweep import study as study_module
from jaxtaxi.sweep.plots import draw_figures

CASE = jt.config.example_case_path()
ARGS = ["sweep", str(CASE), "--speeds", "12,16", "--duration", "0.5", "--output-rate", "256", "--chunk", "1",
        "--workers", "0", "--no-plots"]


def _plan():
    return plan_sweep(jt.load_case(CASE), Grid.build([12.0, 16.0], 0.5), duration=0.5, output_rate=256.0, chunk=1)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("store") / "study.nc"
    run_sweep(_plan(), out, workers=0)
    return out


def _damage(path, variable: str) -> None:
    import h5py

    with h5py.File(path, "r") as fh:
        info = fh[variable].id.get_chunk_info(0)
    with open(path, "r+b") as fh:
        fh.seek(info.byte_offset)
        fh.write(b"\x7f" * min(4096, info.size))



def test_a_damaged_finished_store_is_refused_by_the_rerun_the_plots_and_the_readers(capsys, reference, tmp_path):
    out = tmp_path / "study.nc"
    shutil.copy(reference, out)
    _damage(out, "pilot_az")
    message = cli_error(capsys, [*ARGS, "--out", str(out)])
    assert f"--out = '{out}'" in message and "variable pilot_az" in message and "delete it to run the sweep again" in message
    with pytest.raises(ResultsFileError, match="variable pilot_az"):
        draw_figures(out, tmp_path)
    assert not list(tmp_path.glob("*.png"))
    with pytest.raises(ResultsFileError, match=r"variable pilot_az.*the file is damaged"):
        read_store(out)


def test_a_truncated_part_is_named_and_computed_again(capsys, reference, tmp_path):
    out = tmp_path / "study.nc"
    run_sweep(_plan(), out, workers=0, stop_after=2)  # both data parts, no store yet
    parts = out.with_name("study.nc.parts")
    part = parts / "data-00001.nc"
    data = part.read_bytes()
    part.write_bytes(data[: len(data) // 3])
    outcome = run_sweep(_plan(), out, workers=0)
    err = capsys.readouterr().err
    assert f"note: {part} is damaged" in err and "computing it again" in err
    assert outcome.state == "resume" and outcome.chunks_integrated == 1 and outcome.chunks_skipped == 1
    assert out.read_bytes() == reference.read_bytes()


def test_a_part_failing_its_checksum_is_computed_again(capsys, reference, tmp_path):
    out = tmp_path / "study.nc"
    run_sweep(_plan(), out, workers=0, stop_after=1)
    part = out.with_name("study.nc.parts") / "data-00000.nc"
    _damage(part, "pilot_az")
    outcome = run_sweep(_plan(), out, workers=0)
    assert f"note: {part} is damaged" in capsys.readouterr().err
    assert outcome.chunks_integrated == 2 and out.read_bytes() == reference.read_bytes()


def test_a_second_sweep_on_a_store_in_use_is_refused(tmp_path, monkeypatch):
    out = tmp_path / "study.nc"
    run_sweep(_plan(), out, workers=0, stop_after=1)
    lock = out.with_name("study.nc.parts") / "lock"
    with open(lock, "a+") as held:  # as another sweep would hold it
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.truncate(0)
        held.write("4242")
        held.flush()
        monkeypatch.setattr(study_module, "integrate_chunk", lambda *a, **k: pytest.fail("integrated a locked store"))
        with pytest.raises(ParameterError, match=r"no other sweep is writing \(process 4242 holds .*lock\)"):
            run_sweep(_plan(), out, workers=0)
    monkeypatch.undo()
    assert run_sweep(_plan(), out, workers=0).chunks_integrated == 1  # the lock is free again


def test_an_existing_file_that_is_no_store_is_refused_and_left(capsys, tmp_path, monkeypatch):
    out = tmp_path / "study.nc"
    out.write_bytes(b"someone's notes")
    os.chmod(out, 0o444)
    monkeypatch.setattr(study_module, "integrate_chunk", lambda *a, **k: pytest.fail("integrated before refusing"))
    message = cli_error(capsys, [*ARGS, "--out", str(out)])
    assert "a new file name or a sweep store: this file exists and is not one" in message
    assert out.read_bytes() == b"someone's notes"


def test_a_read_only_finished_store_is_still_reported_complete(reference, tmp_path):
    out = tmp_path / "study.nc"
    shutil.copy(reference, out)
    os.chmod(out, 0o444)
    assert run_sweep(_plan(), out, workers=0).state == "complete"


def test_the_lock_of_a_finished_sweep_is_gone_with_its_parts(reference):
    assert not reference.with_name("study.nc.parts").exists()


def test_a_store_without_checksums_holding_absurd_values_is_not_drawn(reference, tmp_path):
    import xarray as xr

    with xr.open_dataset(reference, engine="h5netcdf", decode_cf=False) as ds:
        ds = ds.load()
    ds["pilot_az"].values.flat[7] = 1.9e307  # as a store written before checksums, then damaged
    out = tmp_path / "old.nc"
    ds.to_netcdf(out, engine="h5netcdf", encoding={n: {"_FillValue": None} for n in ds.variables if ds[n].dtype.kind == "f"})
    with pytest.raises(ResultsFileError, match=r"max \|a_z\| 1.9e\+307 m/s\^2.*the store is damaged"):
        draw_figures(out, tmp_path)
    assert not list(tmp_path.glob("*.png"))
