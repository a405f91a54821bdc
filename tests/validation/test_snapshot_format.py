"""Snapshots follow the GADGET/SWIFT layout of DESIGN.md section 2 and load in yt."""

import h5py
import numpy as np
import pytest

from conftest import run_problem
from kilonova.snapshot import list_snapshots


@pytest.fixture(scope="module")
def sod2d_run(tmp_path_factory):
    directory = tmp_path_factory.mktemp("sod2d")
    run_problem("sod2d", directory, "TimeIntegration:end_time=0.05")
    return directory


def test_header_and_datasets(sod2d_run):
    path = list_snapshots(sod2d_run)[-1]
    assert not list(sod2d_run.glob("*.tmp")), "temporary files left behind"
    with h5py.File(path) as f:
        header = f["Header"].attrs
        n = f["PartType0/Masses"].shape[0]
        assert list(header["NumPart_ThisFile"]) == [n, 0, 0, 0, 0, 0]
        assert list(header["NumPart_Total"]) == [n, 0, 0, 0, 0, 0]
        assert len(header["MassTable"]) == 6 and header["NumFilesPerSnapshot"] == 1
        assert header["Time"] == pytest.approx(0.05, abs=0) and header["Redshift"] == 0.0
        assert header["Dimension"] == 2
        for name in ("Code", "KernelName", "Scheme"):
            dtype = f["Header"].attrs.get_id(name).dtype
            assert h5py.check_string_dtype(dtype).length is not None, f"{name} is variable-length"
        assert header["Code"] == b"kilonova" and header["KernelName"] == b"M4"
        assert header["KernelSupportRadius"] == 2.0
        lengths = header["BoxLengths"]
        assert header["BoxSize"] == lengths.max()
        x = f["PartType0/Coordinates"][...]
        assert x.shape == (n, 3) and np.all(x[:, 2] == 0.0)
        assert np.all(x[:, :2] >= 0.0) and np.all(x[:, :2] < lengths[:2])
        for name in ("Velocities", "Density", "InternalEnergy", "Pressure", "SmoothingLength",
                     "SoundSpeed", "ParticleIDs"):
            assert f["PartType0"][name].shape[0] == n
            assert "U_L exponent" in f["PartType0"][name].attrs
        ids = f["PartType0/ParticleIDs"][...]
        assert len(np.unique(ids)) == n
        assert f["Parameters"].attrs["Problem:type"] == b"sod"
        assert "Unit length in cgs (U_L)" in f["Units"].attrs
        # The stored pressure is the EOS of the stored state.
        gamma = float(f["Parameters"].attrs["EOS:gamma"])
        rho, u = f["PartType0/Density"][...], f["PartType0/InternalEnergy"][...]
        np.testing.assert_allclose(f["PartType0/Pressure"][...], (gamma - 1) * rho * u,
                                   rtol=1e-14)


def test_yt_loads_a_snapshot_without_arguments(sod2d_run):
    yt = pytest.importorskip("yt")
    path = list_snapshots(sod2d_run)[-1]
    ds = yt.load(str(path))
    data = ds.all_data()
    density = np.sort(data["PartType0", "Density"].d)
    with h5py.File(path) as f:
        expected = np.sort(f["PartType0/Density"][...])
        assert len(density) == f["Header"].attrs["NumPart_Total"][0]
    np.testing.assert_array_equal(density, expected)
    assert float(ds.current_time.d) == pytest.approx(0.05)
