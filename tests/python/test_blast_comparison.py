"""The blast-wave (Sedov) comparison on synthetic lattice snapshots.

Particles sit on a cubic (square) lattice with spacing 0.5/cells, either in
the octant [0, 0.5]^d with the blast at the origin, or mirrored into the
full box [0, 1]^d around the blast at its centre.  Their values are the
exact Sedov solution, at their own radius or at a radius shifted outwards by
delta, which models a shock lagging by delta; the L1 errors of that shift
are bounded below and above by the estimate derived in
``shifted_profile_bounds``.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import kilonova
from kilonova.analysis import main
from kilonova.comparison import compare_snapshot
from kilonova.sedov import SedovSolution
from kilonova.snapshot import read_snapshot

GAMMA = 5.0 / 3.0
TIME = 0.05
CELLS = 32
BIN_WIDTH = 0.0025  # the default: 0.0025 of the full domain's side, 1
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
BLAST_KEYS = {
    "snapshot", "time", "n_particles", "l1", "shock_radius", "shock_radius_exact",
    "shock_radius_error", "peak_density", "energy_error",
}
SEDOV_PARAMETERS = {
    "Problem:type": "sedov",
    "Problem:dimension": "3",
    "Problem:energy": "1.0",
    "Problem:ambient_density": "1.0",
    "Problem:ambient_pressure": "1e-5",
    "Problem:octant": "true",
    "EOS:gamma": "1.6666666666666667",
}


def lattice(octant, cells=CELLS, dimension=3):
    """Lattice positions (N x 3) and the blast centre they are placed around."""
    spacing = 0.5 / cells
    axis = (np.arange(cells if octant else 2 * cells) + 0.5) * spacing
    grids = np.meshgrid(*([axis] * dimension), indexing="ij")
    positions = np.zeros((axis.size**dimension, 3))
    positions[:, :dimension] = np.stack([grid.ravel() for grid in grids], axis=1)
    centre = np.zeros(3) if octant else np.where(np.arange(3) < dimension, 0.5, 0.0)
    return positions, centre


def blast_fields(positions, centre, solution, shift=0.0, time=TIME):
    """Exact Sedov values at radius r + shift for particles at radius r."""
    offsets = positions - centre
    radius = np.sqrt(np.sum(offsets**2, axis=1))
    density, speed, pressure = solution.profiles(radius + shift, time)
    direction = offsets / np.where(radius > 0.0, radius, 1.0)[:, None]
    return {
        "coordinates": positions,
        "velocities": direction * speed[:, None],
        "density": density,
        "pressure": pressure,
        "internal_energy": pressure / ((GAMMA - 1.0) * density),
    }


@pytest.fixture
def blast_run(tmp_path, write_snapshot):
    """Write a one-snapshot blast run; returns its directory.

    ``blast_run(name, octant=, cells=, dimension=, shift=, parameters=,
    modify=)``; ``modify`` may change the fields before they are written.
    """

    def make(name="run", octant=True, cells=CELLS, dimension=3, shift=0.0,
             parameters=None, modify=None, time=TIME):
        run = tmp_path / name
        run.mkdir()
        chosen = dict(SEDOV_PARAMETERS, **{
            "Problem:octant": "true" if octant else "false",
            "Problem:dimension": str(dimension),
        })
        chosen.update(parameters or {})
        solution = SedovSolution(
            dimension, GAMMA, energy=float(chosen["Problem:energy"]),
            ambient_pressure=float(chosen["Problem:ambient_pressure"]),
        )
        positions, centre = lattice(octant, cells, dimension)
        fields = blast_fields(positions, centre, solution, shift, max(time, 1e-12))
        if modify is not None:
            modify(fields)
        side = 0.5 if octant else 1.0
        write_snapshot(
            run / "snapshot_0001.hdf5",
            time=time,
            parameters=chosen,
            dimension=dimension,
            box_lengths=tuple(side if axis < dimension else 0.0 for axis in range(3)),
            **fields,
        )
        return run

    return make


def compare_json(capsys, *arguments):
    assert main(["compare", *map(str, arguments), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def octant_radii(cells=CELLS, dimension=3):
    positions, _ = lattice(True, cells, dimension)
    return np.sqrt(np.sum(positions**2, axis=1))


def shifted_profile_bounds(solution, time, delta):
    """Bounds on the L1 error of each field when values are the exact ones at r + delta.

    Over the region r < 1.2 R of a uniform particle distribution, with S(r)
    the area of the sphere of radius r, f increasing from f(0) to f2 inside
    the shock and ambient f_a outside:
    - for r < R - delta, 0 <= f(r + delta) - f(r) and
      int S(r) (f(r + delta) - f(r)) dr <= S(R) delta (f2 - f(0));
    - in the shell R - delta < r < R the error is f(r) - f_a, between
      f(R - delta) - f_a and f2 - f_a;
    - beyond R both are ambient.
    Divided by N max|f| = n V(1.2 R) f2 with V = S(R) 1.2^d R / d this gives,
    in 3D, lower = 3 delta (R - delta)^2 (f(R - delta) - f_a) / (1.2^3 R^3 f2)
    and upper = 3 delta (2 f2 - f(0) - f_a) / (1.2^3 R f2).  The lattice sum
    stands for the integrals; 10% slack covers its discreteness.
    """
    radius = solution.shock_radius(time)
    jump = solution.post_shock(time)
    behind = solution.profiles(np.array([0.0, radius - delta]), time)
    bounds = {}
    for name, f2, ambient, values in (
        ("density", jump.density, solution.density, behind[0]),
        ("radial_velocity", jump.velocity, 0.0, behind[1]),
        ("pressure", jump.pressure, solution.ambient_pressure, behind[2]),
    ):
        volume = 1.2**3 * radius**3 / 3.0  # V(1.2 R) / S(R) * R^2
        lower = delta * (radius - delta) ** 2 * (values[1] - ambient) / (volume * f2)
        upper = delta * radius**2 * (2.0 * f2 - values[0] - ambient) / (volume * f2)
        bounds[name] = (0.9 * lower, 1.1 * upper)
    return bounds


def assert_peak_bin_near(measured, shock):
    """The peak bin is the one holding the shock or the one below it.

    Inside the shock rho increases with r, so of the bins wholly inside, the
    outermost has the highest mean; the bin holding the shock may have a
    lower one, diluted by ambient particles.  Their centres lie within w/2
    and 3w/2 of the shock (the lattice's radial gaps near R, spacing^2 / R
    < 1e-3, leave no bin there empty).  The same argument gives the floor
    rho(R - 2 w) of the peak density.
    """
    assert shock - 1.5 * BIN_WIDTH <= measured <= shock + 0.5 * BIN_WIDTH


def test_exact_lattice(capsys, blast_run):
    result = compare_json(capsys, blast_run())
    solution = SedovSolution(3, GAMMA)
    radius = solution.shock_radius(TIME)
    assert set(result) == BLAST_KEYS
    assert result["time"] == TIME
    assert result["n_particles"] == np.count_nonzero(octant_radii() < 1.2 * radius)
    assert result["shock_radius_exact"] == pytest.approx(radius, rel=1e-13)
    assert set(result["l1"]) == {"density", "radial_velocity", "pressure"}
    # Values exact at each particle's own radius: only round-off remains.
    for name, value in result["l1"].items():
        assert value < 1e-12, name

    assert_peak_bin_near(result["shock_radius"], radius)
    assert abs(result["shock_radius"] - radius) <= BIN_WIDTH  # holds on this lattice
    assert result["shock_radius_error"] == pytest.approx(
        (result["shock_radius"] - radius) / radius, rel=1e-12
    )
    floor = solution.profiles(np.array([radius - 2.0 * BIN_WIDTH]), TIME)[0][0]
    assert floor <= result["peak_density"] <= 4.0
    assert result["energy_error"] is None


def test_lagging_profile_has_bounded_errors(capsys, blast_run):
    delta = 0.5 * BIN_WIDTH
    result = compare_json(capsys, blast_run(shift=delta))
    solution = SedovSolution(3, GAMMA, ambient_pressure=1e-5)
    for name, (lower, upper) in shifted_profile_bounds(solution, TIME, delta).items():
        assert lower <= result["l1"][name] <= upper, name
    assert_peak_bin_near(result["shock_radius"], solution.shock_radius(TIME) - delta)


def test_octant_matches_the_mirrored_full_box(capsys, blast_run):
    """The octant and its 8 mirror images give the same binned and particle errors."""
    shift = 0.5 * BIN_WIDTH
    octant = compare_json(capsys, blast_run("octant", octant=True, shift=shift))
    full = compare_json(capsys, blast_run("full", octant=False, shift=shift))
    assert full["n_particles"] == 8 * octant["n_particles"]
    for key in ("shock_radius", "shock_radius_exact", "peak_density"):
        assert full[key] == pytest.approx(octant[key], rel=1e-12), key
    for name, value in octant["l1"].items():
        assert value > 1e-3
        assert full["l1"][name] == pytest.approx(value, rel=1e-9), name


def test_two_dimensional_blast(capsys, blast_run):
    """A quarter plane with E = 2 per unit length; z is ignored."""
    cells = 200
    run = blast_run(dimension=2, cells=cells, parameters={"Problem:energy": "2.0"})
    result = compare_json(capsys, run)
    radius = SedovSolution(2, GAMMA, energy=2.0).shock_radius(TIME)
    assert result["shock_radius_exact"] == pytest.approx(radius, rel=1e-13)
    assert result["n_particles"] == np.count_nonzero(
        octant_radii(cells, 2) < 1.2 * radius
    )
    assert_peak_bin_near(result["shock_radius"], radius)
    for name, value in result["l1"].items():
        assert value < 1e-12, name


def test_energy_error_from_the_conserved_log(capsys, blast_run):
    """(E(t) - E(0)) / E(0), with E(t) the last row logged by the snapshot's time."""
    run = blast_run()
    start = 0.125
    (run / "conserved.csv").write_text(
        "step,time,dt,mass,momentum_x,momentum_y,momentum_z,"
        "kinetic_energy,internal_energy,total_energy\n"
        f"0,0,0.001,1,0,0,0,0,{start},{start}\n"
        f"10,0.025,0.001,1,0,0,0,0.03,0.095,{start * (1 + 1e-4)}\n"
        f"20,{TIME},0.001,1,0,0,0,0.04,0.085,{start * (1 - 3e-4)}\n"
    )
    assert compare_json(capsys, run)["energy_error"] == pytest.approx(-3e-4, rel=1e-9)


def test_frozen_particles_are_not_compared(capsys, blast_run):
    radius = octant_radii()
    shell = (radius > 0.3) & (radius < 0.34)  # behind the shock at 0.347

    def spoil(fields):
        fields["density"][shell] = 99.0
        fields["pressure"][shell] = 99.0

    def spoil_and_freeze(fields):
        spoil(fields)
        fields["frozen"] = shell.astype(np.uint8)

    assert compare_json(capsys, blast_run(modify=spoil))["l1"]["density"] > 0.1
    result = compare_json(capsys, blast_run("frozen", modify=spoil_and_freeze))
    assert result["n_particles"] == np.count_nonzero(
        (radius < 1.2 * SedovSolution(3, GAMMA).shock_radius(TIME)) & ~shell
    )
    assert result["l1"]["density"] < 1e-12
    assert result["peak_density"] <= 4.0


def test_region_bound_can_be_overridden(capsys, blast_run):
    result = compare_json(capsys, blast_run(), "--xmax", 0.2)
    assert result["n_particles"] == np.count_nonzero(octant_radii() < 0.2)


def test_comparison_object(blast_run):
    run = blast_run(shift=0.5 * BIN_WIDTH)
    comparison = compare_snapshot(read_snapshot(run / "snapshot_0001.hdf5"))
    assert comparison.octant and comparison.dimension == 3
    np.testing.assert_array_equal(comparison.centre, [0.0, 0.0, 0.0])
    assert comparison.binned.width == pytest.approx(BIN_WIDTH)
    assert comparison.binned.counts.sum() == comparison.coordinate.size
    assert comparison.shock_radius in comparison.binned.centres
    assert np.nanmax(comparison.binned.means["density"]) == comparison.peak_density


def test_exact_curve_jumps_at_the_shock(blast_run):
    """The drawn exact density jumps at R from the post-shock value to the ambient one.

    The curve's nearest points below and above R must lie within 1e-6 of its
    extent (far above round-off, far below the grid's spacing), so the check
    does not ask any point to agree with R in the last bit.
    """
    comparison = compare_snapshot(read_snapshot(blast_run() / "snapshot_0001.hdf5"))
    density = next(p for p in comparison.profiles if p.name == "density")
    radius = comparison.shock_radius_exact
    curve = comparison.curve_coordinate
    tolerance = 1e-6 * (curve[-1] - curve[0])
    below = np.flatnonzero(curve < radius)[-1]
    above = np.flatnonzero(curve > radius)[0]
    assert radius - curve[below] < tolerance and curve[above] - radius < tolerance
    post_shock = comparison.solution.post_shock(comparison.time).density
    assert density.exact_on_curve[below] == pytest.approx(post_shock, rel=1e-6)
    assert density.exact_on_curve[above] == comparison.solution.density
    assert post_shock > 3.9 * comparison.solution.density


def test_table_output(capsys, blast_run):
    run = blast_run()
    assert main(["compare", str(run)]) == 0
    output = capsys.readouterr().out
    assert "problem:   sedov" in output
    for fragment in ("shock radius:", "measured", "exact", "peak density:",
                     "energy error:  n/a", "radial_velocity", "pressure"):
        assert fragment in output


def test_module_prints_json_and_writes_plot(blast_run, tmp_path, run_module):
    output = tmp_path / "blast.png"
    completed = run_module("compare", blast_run(shift=0.5 * BIN_WIDTH), "--json",
                           "--plot", output)
    assert completed.returncode == 0, completed.stderr
    assert set(json.loads(completed.stdout)) == BLAST_KEYS
    assert output.read_bytes()[:8] == PNG_SIGNATURE


def test_plot_command(blast_run, tmp_path, capsys):
    output = tmp_path / "plot.png"
    assert main(["plot", str(blast_run()), "--output", str(output)]) == 0
    assert output.read_bytes()[:8] == PNG_SIGNATURE


def test_initial_snapshot_is_refused(blast_run, capsys):
    assert main(["compare", str(blast_run(time=0.0))]) == 2
    assert "t > 0" in capsys.readouterr().err


def test_singular_gamma_is_reported(blast_run, capsys):
    assert main(["compare", str(blast_run(parameters={"EOS:gamma": "7"}))]) == 2
    assert "singular" in capsys.readouterr().err
