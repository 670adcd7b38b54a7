"""Orthonormalised Craig-Bampton basis: orthonormality, rigid modes, static completeness."""

import numpy as np
import pytest

from jaxtaxi.nastran.bdf import read_fe_model
from jaxtaxi.nastran.modes import craig_bampton, fe_shapes, normal_modes, static_solution

E, NU, RHO = 7.0e10, 0.3, 2700.0


def frame_deck(tmp_path, spc: bool):
    """Free-free (or clamped at grid 1) beam 'airframe': 20 CBEAMs, lumped masses and an offset
    CONM2, a branch (a 'wing' CBAR) tied by RBE2."""
    cards = [f"MAT1,1,{E},,{NU},{RHO}", "PBEAM,1,1,2.0e-2,3.0e-4,5.0e-4,,6.0e-4", "PBAR,2,1,1.0e-2,1.0e-4,4.0e-4,2.0e-4"]
    cards += [f"GRID,{i + 1},,{0.5 * i},0.,0." for i in range(21)]
    cards += [f"CBEAM,{i + 1},1,{i + 1},{i + 2},0.,0.,1." for i in range(20)]
    cards += ["GRID,30,,5.,0.,-0.5", "RBE2,40,11,123456,30"]
    cards += [f"GRID,{31 + i},,5.,{0.6 * (i + 1)},-0.5" for i in range(6)]
    cards += ["CBAR,50,2,30,31,0.,0.,1."] + [f"CBAR,{51 + i},2,{31 + i},{32 + i},0.,0.,1." for i in range(5)]
    cards += ["CONM2,60,36,0,40.,0.1,0.,0.2\n,2.,,3.,,,4.", "CONM2,61,21,,80."]
    if spc:
        cards.append("SPC1,1,123456,1")
    path = tmp_path / ("clamped.bdf" if spc else "free.bdf")
    path.write_text(("SOL 103\nCEND\nSPC = 1\n" if spc else "SOL 103\nCEND\n") + "BEGIN BULK\n" + "\n".join(cards) + "\nENDDATA\n")
    return read_fe_model(path)


@pytest.fixture(scope="module")
def free(tmp_path_factory):
    fe = frame_deck(tmp_path_factory.mktemp("cb"), spc=False)
    return fe, craig_bampton(fe, {21: "123456", 36: "123", 11: "123456"}, n_modes=10)


def test_orthonormal(free):
    fe, cb = free
    phi = fe_shapes(fe, cb)
    assert cb.n_modes == 10 + 15
    gm = phi.T @ (fe.mass @ phi)
    gk = phi.T @ (fe.stiffness @ phi)
    assert np.abs(gm - np.eye(cb.n_modes)).max() < 1e-9
    assert np.abs(gk - np.diag(cb.eigenvalues)).max() < 1e-9 * cb.eigenvalues.max()
    np.testing.assert_allclose(cb.frequencies_hz, np.sqrt(cb.eigenvalues) / (2 * np.pi))


def test_rigid_modes_identified_and_orthogonal_to_elastic(free):
    fe, cb = free
    assert cb.is_rigid.sum() == 6 and cb.is_rigid[:6].all()
    phi = fe_shapes(fe, cb)
    cross = phi[:, cb.is_rigid].T @ (fe.mass @ phi[:, ~cb.is_rigid])
    assert np.abs(cross).max() < 1e-9
    # rigid modes span the rigid-body motions: they carry the whole mass in each translation
    r = fe.rigid_body_modes()
    coef = phi[:, cb.is_rigid].T @ (fe.mass @ r[:, :3])
    np.testing.assert_allclose(np.diag(coef.T @ coef), fe.total_mass(), rtol=1e-9)


def test_low_modes_bound_free_free_modes_from_above(free):
    fe, cb = free
    exact = normal_modes(fe, n_modes=12)
    assert exact.is_rigid.sum() == 6
    ratio = cb.eigenvalues[6:12] / exact.eigenvalues[6:12]
    assert np.all(ratio >= 1 - 1e-9) and np.all(ratio < 1.05)


def test_static_deflection_from_reduced_basis_equals_full_solution(tmp_path):
    fe = frame_deck(tmp_path, spc=True)
    interface = {21: "123456", 36: "123456"}
    cb = craig_bampton(fe, interface, n_modes=5)
    assert not cb.is_rigid.any()
    for grid, comp in ((21, 3), (36, 3), (36, 2), (21, 5)):
        full = static_solution(fe, {(grid, comp): 1.0})
        for g in interface:
            i = fe.grid_index(g)
            reduced = cb.shapes[g] @ (cb.shapes[grid][comp - 1] / cb.eigenvalues)
            expected = full[6 * i : 6 * i + 6]
            assert np.abs(reduced - expected).max() <= 1e-6 * np.abs(expected).max()


def test_station_shapes_and_frequency_selection(free):
    fe, cb = free
    st = cb.station_shapes({"tail": 21, "wing tip": 36})
    assert st.shape == (2, 3, cb.n_modes)
    np.testing.assert_array_equal(st[1], cb.shapes[36][:3])
    band = normal_modes(fe, n_modes=3, f_range_hz=(1.0, None))
    full = normal_modes(fe, n_modes=9)
    np.testing.assert_allclose(band.eigenvalues, full.eigenvalues[6:9], rtol=1e-9)
    assert not band.is_rigid.any()


def test_sparse_solver_matches_dense(free, monkeypatch):
    import jaxtaxi.nastran.modes as modes

    fe, _ = free
    dense = normal_modes(fe, n_modes=12)
    monkeypatch.setattr(modes, "DENSE_LIMIT", 10)
    sparse = normal_modes(fe, n_modes=12)
    np.testing.assert_array_equal(sparse.is_rigid, dense.is_rigid)
    np.testing.assert_allclose(sparse.eigenvalues[6:], dense.eigenvalues[6:], rtol=1e-9)


def test_residual_flexibility_restores_static_compliance(tmp_path):
    """Keeping only modes below a cut-off plus the residual flexibility of those above gives the
    full static flexibility at the interface stations."""
    fe = frame_deck(tmp_path, spc=True)
    interface = {21: "123456", 36: "123456"}
    cb = craig_bampton(fe, interface, n_modes=5)
    stations = {"tail": 21, "tip": 36}
    f_cut = float(np.median(cb.frequencies_hz))
    low = cb.frequencies_hz <= f_cut
    phi = cb.station_shapes(stations).reshape(6, cb.n_modes)
    kept = (phi[:, low] / cb.eigenvalues[low]) @ phi[:, low].T
    total = kept + cb.residual_flexibility(stations, f_cut)
    for k, (grid, comp) in enumerate((g, c) for g in stations.values() for c in (1, 2, 3)):
        full = static_solution(fe, {(grid, comp): 1.0})
        expected = np.concatenate([full[6 * fe.grid_index(g) : 6 * fe.grid_index(g) + 3] for g in stations.values()])
        np.testing.assert_allclose(total[:, k], expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())
    assert np.abs(cb.residual_flexibility(stations, 1e9)).max() == 0.0
