"""`kilonova eos-table`: the file it writes is a stellarcollapse.org table
that h5py reads with the dataset names, shapes ([ye][temp][rho]) and units
that readers of that format expect, a grid outside the EOS's domain is
refused (exit code 2) while the default grid is cut to it, and bad options
exit with code 2.
"""

import subprocess

import h5py
import numpy as np
import pytest

from conftest import ENGINE

K_BOLTZMANN = 1.380649e-16  # erg/K, CODATA 2018
MEV_ERG = 1.602176634e-6
ATOMIC_MASS_UNIT = 1.66053906660e-24  # g
MEV_IN_KELVIN = MEV_ERG / K_BOLTZMANN

TABLES_3D = ["logpress", "logenergy", "entropy", "munu", "cs2", "dedt", "dpdrhoe", "dpderho",
             "muhat", "mu_e", "mu_p", "mu_n", "Xa", "Xh", "Xn", "Xp", "Abar", "Zbar", "gamma"]


def eos_table(*arguments):
    return subprocess.run([str(ENGINE), "eos-table", *map(str, arguments)], capture_output=True,
                          text=True, timeout=120)


@pytest.fixture(scope="module", autouse=True)
def engine_exists():
    if not ENGINE.exists():
        pytest.fail(f"{ENGINE} is missing: run `make build` first")


def test_help():
    result = eos_table("--help")
    assert result.returncode == 0
    assert "-P EOS:key=value" in result.stdout and "--n-T" in result.stdout
    main_help = subprocess.run([str(ENGINE), "--help"], capture_output=True, text=True,
                               timeout=60)
    assert "kilonova eos-table --output FILE.h5" in main_help.stdout


def test_table_layout_and_units(tmp_path):
    out = tmp_path / "ideal.h5"
    gamma, mu = 1.4, 0.6
    result = eos_table("--output", out, "--rho-min", 1e-8, "--rho-max", 1e2, "--n-rho", 9,
                       "--T-min", 1e3, "--T-max", 1e8, "--n-T", 7, "--ye", "0.1,0.3,0.5",
                       "-P", "EOS:type=maxwell_boltzmann", "-P", f"EOS:gamma={gamma}", "-P", f"EOS:mu={mu}")
    assert result.returncode == 0, result.stderr
    assert not (tmp_path / "ideal.h5.tmp").exists()
    with h5py.File(out, "r") as f:
        for name in ["pointsrho", "pointstemp", "pointsye"]:
            assert f[name].shape == (1,) and f[name].dtype.kind == "i"
        assert (f["pointsrho"][0], f["pointstemp"][0], f["pointsye"][0]) == (9, 7, 3)
        assert f["logrho"].shape == (9,) and f["logtemp"].shape == (7,) and f["ye"].shape == (3,)
        for name in TABLES_3D:
            assert f[name].shape == (3, 7, 9), name  # [ye][temp][rho]
        shift = f["energy_shift"][0]
        logrho, logtemp = f["logrho"][:], f["logtemp"][:]
        np.testing.assert_allclose(logrho[[0, -1]], [-8.0, 2.0])
        np.testing.assert_allclose(10.0 ** logtemp[[0, -1]] * MEV_IN_KELVIN, [1e3, 1e8])  # MeV
        np.testing.assert_allclose(f["ye"][:], [0.1, 0.3, 0.5])
        rho = 10.0 ** logrho[None, None, :]
        T = 10.0 ** logtemp[None, :, None] * MEV_IN_KELVIN
        R = K_BOLTZMANN / (mu * ATOMIC_MASS_UNIT)
        P, u = rho * R * T, R * T / (gamma - 1)
        np.testing.assert_allclose(f["logpress"][:], np.broadcast_to(np.log10(P), (3, 7, 9)),
                                   rtol=0, atol=1e-12)  # dyn/cm^2
        np.testing.assert_allclose(10.0 ** f["logenergy"][:] - shift,
                                   np.broadcast_to(u, (3, 7, 9)), rtol=1e-12)  # erg/g
        np.testing.assert_allclose(f["cs2"][:], np.broadcast_to(gamma * P / rho, (3, 7, 9)),
                                   rtol=1e-12)  # cm^2/s^2
        np.testing.assert_allclose(f["gamma"][:], gamma, rtol=1e-12)


@pytest.mark.parametrize("arguments", [
    [],
    ["--output"],
    ["--output", "x.h5", "--n-rho", "1"],
    ["--output", "x.h5", "--T-min", "abc"],
    ["--output", "x.h5", "--frobnicate", "1"],
    ["--output", "x.h5", "--gamma", "1.4"],
    ["--output", "x.h5", "-P", "Units:system=cgs"],
    ["--output", "x.h5", "-P", "EOS:type=ideal_gas"],
])
def test_bad_options_exit_2(tmp_path, arguments):
    arguments = [str(tmp_path / a) if a == "x.h5" else a for a in arguments]
    result = eos_table(*arguments)
    assert result.returncode == 2, result.stderr
    assert "eos-table" in result.stderr
    assert not (tmp_path / "x.h5").exists()


def test_the_eos_comes_from_the_parameter_system(tmp_path):
    """Any EOS with a temperature, by -P EOS:...; bad keys are the schema's errors."""
    out = tmp_path / "helmholtz.h5"
    result = eos_table("--output", out, "-P", "EOS:type=helmholtz", "-P", "EOS:abar=4", "-P",
                       "EOS:zbar=2", "-P", "EOS:radiation=true", "--rho-min", 1, "--rho-max", 1e3,
                       "--n-rho", 4, "--T-min", 1e6, "--T-max", 1e8, "--n-T", 5)
    assert result.returncode == 0, result.stderr
    with h5py.File(out, "r") as f:
        assert f.attrs["kilonova_source_eos"] in ("helmholtz", b"helmholtz")
        T = 10.0 ** f["logtemp"][:] * MEV_IN_KELVIN
        P = 10.0 ** f["logpress"][0]
        assert np.all(P[-1] > 7.565733250e-15 * T[-1] ** 4 / 3)  # radiation included
    bad = eos_table("--output", tmp_path / "y.h5", "-P", "EOS:muu=1")
    assert bad.returncode == 2 and "EOS:muu" in bad.stderr and "did you mean 'mu'" in bad.stderr


def axes(path):
    """rho [g/cm^3] and T [K] of a written table."""
    with h5py.File(path, "r") as f:
        return 10.0 ** f["logrho"][:], 10.0 ** f["logtemp"][:] * MEV_IN_KELVIN


def test_default_grid_is_cut_to_the_domain_of_the_eos(tmp_path):
    """Helmholtz holds 1e-12 <= rho Y_e <= 1e15 g/cm^3 and 1e3 <= T <= 1e13 K:
    the default grid (1e-12..1e3 g/cm^3, 1e2..1e9 K) starts at its edge instead
    of writing clamped copies of the edge states."""
    out = tmp_path / "h.h5"
    result = eos_table("--output", out, "-P", "EOS:type=helmholtz")
    assert result.returncode == 0, result.stderr
    assert "clamped" not in result.stdout + result.stderr
    rho, T = axes(out)
    assert (len(rho), len(T)) == (61, 71)
    np.testing.assert_allclose([rho[0], rho[-1], T[0], T[-1]], [2e-12, 1e3, 1e3, 1e9],
                               rtol=1e-12)  # Y_e = zbar / abar = 0.5
    with h5py.File(out, "r") as f:
        logpress, dedt = f["logpress"][0], f["dedt"][0]
    # No two rows or columns are the same state.
    assert np.all(np.diff(logpress, axis=0) != 0) and np.all(np.diff(logpress, axis=1) != 0)
    # de/dT on the edge rows is the derivative there (the EOS holds no T < 1e3 K
    # to difference across the edge): against `kilonova eos` at T (1 + 1e-3)^k.
    columns = [0, 30, 60]
    densities = ",".join(f"{r:.17e}" for r in rho[columns])
    for row, steps in [(0, [0, 1]), (-1, [-1, 1])]:
        u = [eos_energies(densities, T[row] * (1 + 1e-3 * k)) for k in steps]
        slope = (u[1] - u[0]) / (T[row] * 1e-3 * (steps[1] - steps[0])) * MEV_IN_KELVIN
        np.testing.assert_allclose(dedt[row, columns], slope, rtol=3e-3)


def eos_energies(densities, temperature):
    """u [erg/g] of helmholtz at the densities (comma-separated) and one T."""
    result = subprocess.run([str(ENGINE), "eos", "helmholtz", "--rho", densities, "--T",
                             f"{temperature:.17e}"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return np.array([float(line.split()[1]) for line in result.stdout.splitlines()
                     if line and not line.startswith("#")])


@pytest.mark.parametrize("option, value, fragments", [
    ("--T-min", 1e2, ["--T-min", "100", "helmholtz", "[1000, 1e+13] K"]),
    ("--T-max", 1e14, ["--T-max", "1e+14", "[1000, 1e+13] K"]),
    ("--rho-min", 1e-12, ["--rho-min", "1e-12", "[2e-12, 2e+15] g/cm^3"]),
    ("--rho-max", 1e16, ["--rho-max", "1e+16", "[2e-12, 2e+15] g/cm^3"]),
])
def test_a_grid_outside_the_domain_is_refused(tmp_path, option, value, fragments):
    out = tmp_path / "h.h5"
    result = eos_table("--output", out, "-P", "EOS:type=helmholtz", option, value)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    assert not out.exists()


def test_a_table_is_retabulated_within_its_own_extent(tmp_path):
    small = tmp_path / "small.h5"
    result = eos_table("--output", small, "--rho-min", 1e-6, "--rho-max", 1, "--n-rho", 7,
                       "--T-min", 1e4, "--T-max", 1e8, "--n-T", 9)
    assert result.returncode == 0, result.stderr
    again = tmp_path / "again.h5"
    result = eos_table("--output", again, "-P", "EOS:type=tabulated", "-P",
                       f"EOS:table_file={small}")
    assert result.returncode == 0, result.stderr
    rho, T = axes(again)
    np.testing.assert_allclose([rho[0], rho[-1], T[0], T[-1]], [1e-6, 1, 1e4, 1e8], rtol=1e-9)
    refused = eos_table("--output", tmp_path / "x.h5", "-P", "EOS:type=tabulated", "-P",
                        f"EOS:table_file={small}", "--T-max", 1e9)
    assert refused.returncode == 2 and "--T-max" in refused.stderr, refused.stderr
