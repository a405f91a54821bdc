"""Comparison of snapshots with the exact solutions of test problems.

Each test problem with a known solution gets one comparison function, keyed
by the run's ``Problem:type`` in ``COMPARISONS``.  A comparison function turns
a snapshot into a ``Comparison``: the particle values, the exact solution at
the particles and on a fine grid (for plots), and the region where errors are
measured.  Reporting and plotting work on that object alone, so adding a
problem (Sedov blast, relativistic shock tube) means adding one function.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from .errors import KilonovaError, UnknownProblemError
from .norms import l1_error
from .riemann import ExactRiemannSolver, GasState
from .snapshot import Snapshot

CURVE_POINTS = 2001


@dataclass
class Profile:
    """One compared quantity: particle values and the exact solution."""

    name: str
    label: str
    particle_values: np.ndarray
    exact_at_particles: np.ndarray
    exact_on_curve: np.ndarray


@dataclass
class Comparison:
    """A snapshot set against its exact solution.

    ``coordinate`` holds the evolved (not frozen) particles' coordinate along
    which the solution is plotted; ``in_region`` marks those that enter the
    error norms, lying strictly between ``region``'s bounds.
    """

    problem_type: str
    snapshot_path: Path
    time: float
    coordinate_label: str
    coordinate: np.ndarray
    in_region: np.ndarray
    region: Tuple[float, float]
    curve_coordinate: np.ndarray
    profiles: List[Profile]

    @property
    def n_compared(self) -> int:
        return int(np.count_nonzero(self.in_region))

    @property
    def l1(self) -> Dict[str, float]:
        """L1 error of each quantity over the particles in the region."""
        return {
            profile.name: l1_error(
                profile.particle_values[self.in_region],
                profile.exact_at_particles[self.in_region],
            )
            for profile in self.profiles
        }


def _resolve_region(
    snapshot: Snapshot,
    lower_key: str,
    upper_key: str,
    lower: Optional[float],
    upper: Optional[float],
) -> Tuple[float, float]:
    """Comparison bounds: explicit values win over the run's parameters.

    A bound that is neither given nor a parameter is left open, so by default
    every evolved particle is compared.
    """
    if lower is None:
        lower = snapshot.parameter(lower_key, default=-np.inf)
    if upper is None:
        upper = snapshot.parameter(upper_key, default=np.inf)
    if not lower < upper:
        raise KilonovaError(f"empty comparison region: {lower} < x < {upper}")
    return float(lower), float(upper)


def _select_region(coordinate: np.ndarray, region: Tuple[float, float]) -> np.ndarray:
    in_region = (coordinate > region[0]) & (coordinate < region[1])
    if not np.any(in_region):
        raise KilonovaError(
            f"no evolved particles in the comparison region {region[0]} < x < {region[1]}"
        )
    return in_region


def _curve_grid(coordinate: np.ndarray) -> np.ndarray:
    """A fine grid over the particles' extent, to draw the exact solution."""
    return np.linspace(np.min(coordinate), np.max(coordinate), CURVE_POINTS)


def _sod_state(snapshot: Snapshot, side: str) -> GasState:
    return GasState(
        density=snapshot.parameter(f"Problem:{side}_density"),
        velocity=snapshot.parameter(f"Problem:{side}_velocity"),
        pressure=snapshot.parameter(f"Problem:{side}_pressure"),
    )


def compare_sod(
    snapshot: Snapshot, lower: Optional[float] = None, upper: Optional[float] = None
) -> Comparison:
    """Sod-type shock tube in 1, 2 or 3 dimensions against the exact Riemann solution.

    The problem is planar whatever the dimension, so every particle is
    compared with the 1D solution at its x coordinate.
    """
    solver = ExactRiemannSolver(
        _sod_state(snapshot, "left"),
        _sod_state(snapshot, "right"),
        snapshot.parameter("EOS:gamma"),
    )
    interface = snapshot.parameter("Problem:interface")
    region = _resolve_region(snapshot, "Problem:x_min", "Problem:x_max", lower, upper)

    evolved = ~snapshot.frozen
    x = snapshot.coordinates[evolved, 0]
    curve_x = _curve_grid(x)

    def exact_fields(positions):
        density, velocity, pressure = solver.sample(positions, snapshot.time, interface)
        return density, velocity, pressure, solver.internal_energy(density, pressure)

    particle_fields = (
        snapshot.density[evolved],
        snapshot.velocities[evolved, 0],
        snapshot.pressure[evolved],
        snapshot.internal_energy[evolved],
    )
    quantities = (
        ("density", r"$\rho$"),
        ("velocity", r"$v_x$"),
        ("pressure", r"$P$"),
        ("internal_energy", r"$u$"),
    )
    profiles = [
        Profile(name, label, values, at_particles, on_curve)
        for (name, label), values, at_particles, on_curve in zip(
            quantities, particle_fields, exact_fields(x), exact_fields(curve_x)
        )
    ]
    return Comparison(
        problem_type="sod",
        snapshot_path=snapshot.path,
        time=snapshot.time,
        coordinate_label="x",
        coordinate=x,
        in_region=_select_region(x, region),
        region=region,
        curve_coordinate=curve_x,
        profiles=profiles,
    )


ComparisonFunction = Callable[[Snapshot, Optional[float], Optional[float]], Comparison]

COMPARISONS: Dict[str, ComparisonFunction] = {
    "sod": compare_sod,
}


def compare_snapshot(
    snapshot: Snapshot, lower: Optional[float] = None, upper: Optional[float] = None
) -> Comparison:
    """Compare a snapshot with the exact solution of its Problem:type.

    ``lower``/``upper`` override the comparison region's bounds.
    """
    problem_type = snapshot.parameter("Problem:type", type=str)
    try:
        compare = COMPARISONS[problem_type]
    except KeyError:
        known = ", ".join(sorted(COMPARISONS))
        raise UnknownProblemError(
            f"no exact solution for Problem:type {problem_type!r} (known: {known})"
        ) from None
    return compare(snapshot, lower, upper)
