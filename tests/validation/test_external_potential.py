"""External gravity (ExternalPotential): forces beyond hydrodynamics add into
the accelerations and the conserved totals (issue 14, item 4).

- An isothermal atmosphere in a uniform field between reflecting walls, in 1D
  and 2D, stays at rest (max |v| < 1e-3 of the sound speed) and keeps its
  exponential profile within 1% over 10 sound-crossing times.
- A dense blob sinking through it converts potential into kinetic and
  thermal energy, and the total including the potential is conserved to 1e-4.
- The potential energy of a point-mass run, as logged and as written per
  particle, equals a brute-force sum over the snapshot's particles.
"""

import math

import h5py
import numpy as np
import pytest

from conftest import run_problem
from kilonova.snapshot import list_snapshots, read_conserved_log

GAMMA = 5.0 / 3.0
ISOTHERMAL_SOUND_SPEED = 1.0  # problems/atmosphere.yaml: P = c^2 rho, g = 1, H = 1
ADIABATIC_SOUND_SPEED = math.sqrt(GAMMA) * ISOTHERMAL_SOUND_SPEED
ATMOSPHERE_1D = ("Problem:dimension=1", "ExternalPotential:acceleration=[-1.0]",
                 "Boundary:x=reflecting")


def particles(path):
    with h5py.File(path, "r") as f:
        # One-element arrays, as SWIFT writes them (docs/snapshots.md).
        dimension = int(f["Header"].attrs["Dimension"].item())
        data = {name: f["PartType0"][name][()] for name in f["PartType0"]}
        data["time"] = float(f["Header"].attrs["Time"].item())
    data["height"] = data["Coordinates"][:, dimension - 1]
    return data


@pytest.fixture(scope="module", params=["1d", "2d"])
def atmosphere(request, tmp_path_factory):
    directory = tmp_path_factory.mktemp(f"atmosphere_{request.param}")
    run_problem("atmosphere", directory, *(ATMOSPHERE_1D if request.param == "1d" else ()))
    return directory


def test_atmosphere_runs_ten_sound_crossing_times(atmosphere):
    crossing = 1.0 / ADIABATIC_SOUND_SPEED  # height 1
    assert particles(list_snapshots(atmosphere)[-1])["time"] >= 10 * crossing


def test_atmosphere_stays_at_rest(atmosphere):
    for path in list_snapshots(atmosphere):
        p = particles(path)
        speed = np.linalg.norm(p["Velocities"], axis=1).max()
        assert speed < 1e-3 * ADIABATIC_SOUND_SPEED, (path.name, speed)


def test_atmosphere_keeps_its_exponential_profile(atmosphere):
    for path in list_snapshots(atmosphere):
        p = particles(path)
        exact = np.exp(-p["height"] / (ISOTHERMAL_SOUND_SPEED**2 / 1.0))
        error = np.abs(p["Density"] / exact - 1.0).max()
        assert error < 0.01, (path.name, error)


@pytest.fixture(scope="module")
def sinking_blob(tmp_path_factory):
    directory = tmp_path_factory.mktemp("blob")
    run_problem("atmosphere", directory, "Problem:blob_density_contrast=3",
                "Problem:blob_radius=0.08", "Problem:blob_height=0.7",
                "TimeIntegration:end_time=1.5", "Output:times=[0.5, 1.0]")
    return directory


def test_sinking_blob_conserves_total_energy_with_the_potential(sinking_blob):
    log = read_conserved_log(sinking_blob)
    total = log["total_energy"]
    assert np.allclose(total, log["kinetic_energy"] + log["internal_energy"] +
                       log["potential_energy"], rtol=1e-14, atol=0)
    # Real motion: the blob releases more than 1% of the total as it sinks.
    released = log["potential_energy"][0] - log["potential_energy"].min()
    assert released > 0.01 * abs(total[0])
    assert log["kinetic_energy"].max() > 0.05 * released
    assert np.abs(total / total[0] - 1.0).max() < 1e-4


def test_sinking_blob_moves_down(sinking_blob):
    first, last = (particles(p) for p in (list_snapshots(sinking_blob)[0],
                                          list_snapshots(sinking_blob)[-1]))
    blob = first["Masses"] > 1.5 * np.exp(-first["height"]) * first["Masses"].min() / np.exp(-1)
    order = np.argsort(first["ParticleIDs"]), np.argsort(last["ParticleIDs"])
    start = first["height"][order[0]][blob[order[0]]].mean()
    end = last["height"][order[1]][blob[order[0]]].mean()
    assert end < start - 0.05


@pytest.mark.parametrize("steps", ["global", "block"])
def test_point_mass_energy_matches_a_brute_force_sum(tmp_path, steps):
    mass, softening, centre = 0.05, 0.05, np.array([0.5, 0.5])
    run_problem("sedov2d", tmp_path, "Problem:particles_per_side=32", "Problem:energy=0.001",
                "Boundary:x=reflecting", "Boundary:y=reflecting",
                "ExternalPotential:type=point_mass", f"ExternalPotential:mass={mass}",
                "ExternalPotential:position=[0.5, 0.5]",
                f"ExternalPotential:softening={softening}", "TimeIntegration:end_time=0.4",
                "Output:times=[0.2]", f"TimeIntegration:time_steps={steps}")
    log = read_conserved_log(tmp_path)
    snapshots = list_snapshots(tmp_path)
    assert len(snapshots) == 3
    for path in snapshots:
        p = particles(path)
        r2 = ((p["Coordinates"][:, :2] - centre) ** 2).sum(axis=1)
        phi = -mass / np.sqrt(r2 + softening**2)
        assert np.allclose(p["Potentials"], phi, rtol=1e-13, atol=0)
        row = np.nonzero(log["time"] == p["time"])[0][-1]
        assert log["potential_energy"][row] == pytest.approx((p["Masses"] * phi).sum(), rel=1e-12)
    # The gas falls in: a third of the total goes from potential to kinetic
    # and thermal energy, and the sum stays.
    total = log["total_energy"]
    assert log["potential_energy"][-1] < log["potential_energy"][0] - 0.2 * abs(total[0])
    assert np.abs(total / total[0] - 1.0).max() < 1e-3
