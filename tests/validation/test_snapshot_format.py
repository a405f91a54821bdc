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
        # Only the five factors: swiftsimio takes every /Units attribute for a unit.
        assert set(f["Units"].attrs) == {f"Unit {q} in cgs (U_{s})" for q, s in [
            ("mass", "M"), ("length", "L"), ("time", "t"), ("current", "I"),
            ("temperature", "T")]}
        assert header["UnitSystem"] == b"code (dimensionless)"
        # SWIFT's one-element arrays (swiftsimio reads value[0]).
        for name in ("Time", "Redshift", "Dimension"):
            assert header[name].shape == (1,), name
        assert f["PartType0/Density"].attrs["U_L exponent"].shape == (1,)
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


# swiftsimio (issue 15, item 12): SWIFT's reader loads a 3D Sedov snapshot
# as it is, its arrays are the file's in code units, and its SPH projection
# of the gas gives the column density rho x depth and conserves the mass.
@pytest.fixture(scope="module")
def sedov3d_run(tmp_path_factory):
    directory = tmp_path_factory.mktemp("sedov3d_16")
    run_problem("sedov3d", directory, "Problem:particles_per_side=16")
    return directory


def swift_load(path):
    swiftsimio = pytest.importorskip("swiftsimio")
    data = swiftsimio.load(str(path))
    # yt's GADGET reader needs a scalar BoxSize (the largest side); SWIFT's
    # projection needs the three sides, which BoxLengths holds.
    with h5py.File(path) as f:
        lengths = f["Header"].attrs["BoxLengths"]
    data.metadata.boxsize = swiftsimio.cosmo_array(
        lengths, data.metadata.boxsize.units, comoving=True, scale_factor=1.0,
        scale_exponent=1)
    return data


def test_swiftsimio_reads_the_particles_in_code_units(sedov3d_run):
    path = list_snapshots(sedov3d_run)[-1]
    data = swift_load(path)
    with h5py.File(path) as f:
        particles = f["PartType0"]
        assert data.metadata.n_gas == particles["Masses"].shape[0] == 16**3
        assert data.metadata.time.to_value() == f["Header"].attrs["Time"][0] > 0
        assert data.metadata.dimension == 3 and data.metadata.scale_factor == 1.0
        assert data.metadata.cosmology is None and data.metadata.gas_gamma == pytest.approx(5 / 3)
        np.testing.assert_array_equal(data.gas.coordinates.to_value(), particles["Coordinates"])
        np.testing.assert_array_equal(data.gas.masses.to_value(), particles["Masses"])
        np.testing.assert_array_equal(data.gas.density.to_value(), particles["Density"])
        np.testing.assert_array_equal(data.gas.smoothing_length.to_value(),
                                      particles["SmoothingLength"])
    # Code units are dimensionless: one code unit of length is written as 1 cm.
    assert str(data.gas.density.units) == "g/cm**3"


def project(path, resolution=64):
    from swiftsimio.visualisation.projection import project_gas
    data = swift_load(path)
    sigma = project_gas(data, resolution=resolution, project="masses", parallel=False)
    pixel_area = (data.metadata.boxsize[0] / resolution) * (data.metadata.boxsize[1] / resolution)
    return data, sigma.to_value(), pixel_area.to_value()


def test_swiftsimio_projects_a_uniform_box_to_rho_times_depth(sedov3d_run):
    # The first snapshot: uniform density (the balloon is hot, not dense).
    path = list_snapshots(sedov3d_run)[0]
    data, sigma, pixel_area = project(path)
    with h5py.File(path) as f:
        rho = f["PartType0/Density"][...]
        depth = f["Header"].attrs["BoxLengths"][2]
    assert np.ptp(rho) / rho.mean() < 0.01
    np.testing.assert_allclose(sigma, rho.mean() * depth, rtol=0.03)
    assert sigma.sum() * pixel_area == pytest.approx(data.gas.masses.to_value().sum(), rel=0.01)


def test_swiftsimio_projection_conserves_the_mass_of_the_blast(sedov3d_run):
    path = list_snapshots(sedov3d_run)[-1]
    data, sigma, pixel_area = project(path)
    assert sigma.max() > 1.5 * sigma.min()  # the shell and the evacuated centre
    assert sigma.sum() * pixel_area == pytest.approx(data.gas.masses.to_value().sum(), rel=0.01)
