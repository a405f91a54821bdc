"""Exact solution of the Riemann problem for an ideal gas (Toro, ch. 4).

Shock tubes are the first test of any hydrodynamics code, and judging a run
needs the exact answer to machine precision, not to the few digits printed in
tables.  The solver here finds the star-region pressure by Newton's method on
Toro's pressure function and samples the self-similar solution at any x and t.

Both sides share one ratio of specific heats.  The left and right waves obey
the same formulas up to a reflection, so each is described once, by a
direction ``side`` (-1 for the left-facing wave, +1 for the right-facing
one), instead of writing every formula twice.
"""

from dataclasses import dataclass
from typing import Tuple

import numpy as np

from .errors import KilonovaError, VacuumError

LEFT = -1
RIGHT = +1
_SIDE_NAMES = {LEFT: "left", RIGHT: "right"}

SHOCK = "shock"
RAREFACTION = "rarefaction"


@dataclass(frozen=True)
class GasState:
    """A uniform ideal-gas state: density, velocity along x, pressure."""

    density: float
    velocity: float
    pressure: float

    def sound_speed(self, gamma: float) -> float:
        """Adiabatic sound speed sqrt(gamma p / rho)."""
        return float(np.sqrt(gamma * self.pressure / self.density))

    def mirrored(self) -> "GasState":
        """The same state seen in a mirror x -> -x (velocity reversed)."""
        return GasState(self.density, -self.velocity, self.pressure)


def ideal_gas_internal_energy(density, pressure, gamma: float):
    """Specific internal energy e = p / ((gamma - 1) rho) of an ideal gas."""
    return np.asarray(pressure) / ((gamma - 1.0) * np.asarray(density))


@dataclass(frozen=True)
class Wave:
    """One of the two nonlinear waves (shock or rarefaction fan).

    ``head_speed`` is the speed of the edge facing the undisturbed state and
    ``tail_speed`` that of the edge facing the star region; for a shock both
    are the shock speed.
    """

    side: int
    kind: str
    head_speed: float
    tail_speed: float
    outer: GasState
    density_star: float
    velocity_star: float
    pressure_star: float
    gamma: float

    @property
    def side_name(self) -> str:
        return _SIDE_NAMES[self.side]

    @property
    def is_shock(self) -> bool:
        return self.kind == SHOCK

    @property
    def shock_speed(self) -> float:
        """Speed of the shock; asking it of a rarefaction is an error."""
        if not self.is_shock:
            raise ValueError(f"the {self.side_name} wave is a rarefaction, not a shock")
        return self.head_speed

    def fill(self, xi, mask, density, velocity, pressure) -> None:
        """Write the solution at similarity coordinates xi[mask] into the arrays.

        The points under ``mask`` must lie on this wave's side of the contact.
        ``outwards`` measures how far a point lies beyond a wave edge, away
        from the contact, so the same comparisons serve both sides.
        """
        outwards_of_head = self.side * (xi - self.head_speed) >= 0.0
        inwards_of_tail = self.side * (xi - self.tail_speed) <= 0.0
        undisturbed = mask & outwards_of_head
        star = mask & inwards_of_tail & ~outwards_of_head
        fan = mask & ~outwards_of_head & ~inwards_of_tail

        density[undisturbed] = self.outer.density
        velocity[undisturbed] = self.outer.velocity
        pressure[undisturbed] = self.outer.pressure

        density[star] = self.density_star
        velocity[star] = self.velocity_star
        pressure[star] = self.pressure_star

        if np.any(fan):
            density[fan], velocity[fan], pressure[fan] = self._inside_fan(xi[fan])

    def _inside_fan(self, xi):
        """Isentropic state inside a rarefaction fan (Toro eqs. 4.56 and 4.63)."""
        gamma, state = self.gamma, self.outer
        sound_speed = state.sound_speed(gamma)
        base = 2.0 / (gamma + 1.0) - self.side * (gamma - 1.0) / (
            (gamma + 1.0) * sound_speed
        ) * (state.velocity - xi)
        density = state.density * base ** (2.0 / (gamma - 1.0))
        velocity = (2.0 / (gamma + 1.0)) * (
            -self.side * sound_speed + 0.5 * (gamma - 1.0) * state.velocity + xi
        )
        pressure = state.pressure * base ** (2.0 * gamma / (gamma - 1.0))
        return density, velocity, pressure


class _SideRelations:
    """Relations across the wave on one side, given the star pressure.

    Toro's pressure function f_K(p) is the velocity jump across that wave;
    it uses the shock (Rankine-Hugoniot) branch above the outer pressure and
    the isentropic rarefaction branch below it.
    """

    def __init__(self, state: GasState, gamma: float, side: int):
        self.state = state
        self.gamma = gamma
        self.side = side
        self.sound_speed = state.sound_speed(gamma)
        self.shock_a = 2.0 / ((gamma + 1.0) * state.density)
        self.shock_b = (gamma - 1.0) / (gamma + 1.0) * state.pressure

    def pressure_function(self, p: float) -> Tuple[float, float]:
        """f_K(p) and its derivative (Toro eqs. 4.6, 4.7 and 4.37)."""
        gamma, p_outer = self.gamma, self.state.pressure
        if p > p_outer:
            root = np.sqrt(self.shock_a / (p + self.shock_b))
            value = (p - p_outer) * root
            derivative = root * (1.0 - 0.5 * (p - p_outer) / (p + self.shock_b))
        else:
            ratio = p / p_outer
            value = 2.0 * self.sound_speed / (gamma - 1.0) * (
                ratio ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0
            )
            derivative = ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (
                self.state.density * self.sound_speed
            )
        return float(value), float(derivative)

    def wave(self, pressure_star: float, velocity_star: float) -> Wave:
        """The wave that connects the outer state to the star region."""
        gamma, state, c = self.gamma, self.state, self.sound_speed
        ratio = pressure_star / state.pressure
        if pressure_star > state.pressure:
            g = (gamma - 1.0) / (gamma + 1.0)
            density_star = state.density * (ratio + g) / (g * ratio + 1.0)
            speed = state.velocity + self.side * c * np.sqrt(
                (gamma + 1.0) / (2.0 * gamma) * ratio + (gamma - 1.0) / (2.0 * gamma)
            )
            kind, head, tail = SHOCK, speed, speed
        else:
            density_star = state.density * ratio ** (1.0 / gamma)
            sound_speed_star = c * ratio ** ((gamma - 1.0) / (2.0 * gamma))
            kind = RAREFACTION
            head = state.velocity + self.side * c
            tail = velocity_star + self.side * sound_speed_star
        return Wave(
            side=self.side,
            kind=kind,
            head_speed=float(head),
            tail_speed=float(tail),
            outer=state,
            density_star=float(density_star),
            velocity_star=float(velocity_star),
            pressure_star=float(pressure_star),
            gamma=gamma,
        )


def _check_state(state: GasState, name: str) -> None:
    """Refuse states the solver cannot treat, with a message saying which."""
    values = (state.density, state.velocity, state.pressure)
    if not all(np.isfinite(values)):
        raise KilonovaError(f"{name} state has non-finite values: {state}")
    if state.density <= 0.0 or state.pressure <= 0.0:
        raise KilonovaError(
            f"{name} state must have positive density and pressure: {state}"
        )


class ExactRiemannSolver:
    """Exact solution of the ideal-gas Riemann problem with one gamma.

    The star state and the waves are computed on construction; ``sample``
    then evaluates the solution anywhere.  Attributes: ``pressure_star``,
    ``velocity_star``, ``density_star_left``, ``density_star_right``,
    ``left_wave``, ``right_wave`` (each a Wave, with its kind and speeds) and
    ``contact_speed``.
    """

    def __init__(
        self,
        left: GasState,
        right: GasState,
        gamma: float,
        tolerance: float = 1e-12,
        max_iterations: int = 200,
    ):
        if not gamma > 1.0:
            raise KilonovaError(f"gamma must exceed 1, got {gamma}")
        _check_state(left, "left")
        _check_state(right, "right")
        self.left_state = left
        self.right_state = right
        self.gamma = float(gamma)
        self._left = _SideRelations(left, self.gamma, LEFT)
        self._right = _SideRelations(right, self.gamma, RIGHT)
        self._check_no_vacuum_generated()

        self.pressure_star = self._solve_pressure_star(tolerance, max_iterations)
        self.velocity_star = self._velocity_star(self.pressure_star)
        self.left_wave = self._left.wave(self.pressure_star, self.velocity_star)
        self.right_wave = self._right.wave(self.pressure_star, self.velocity_star)

    @property
    def density_star_left(self) -> float:
        return self.left_wave.density_star

    @property
    def density_star_right(self) -> float:
        return self.right_wave.density_star

    @property
    def contact_speed(self) -> float:
        return self.velocity_star

    def _velocity_jump(self) -> float:
        return self.right_state.velocity - self.left_state.velocity

    def _check_no_vacuum_generated(self) -> None:
        """Raise if the states separate fast enough to open a vacuum (Toro 4.40)."""
        critical_jump = 2.0 * (self._left.sound_speed + self._right.sound_speed) / (
            self.gamma - 1.0
        )
        if critical_jump <= self._velocity_jump():
            raise VacuumError(
                "the Riemann problem generates vacuum: velocity jump "
                f"{self._velocity_jump():.6g} >= critical {critical_jump:.6g}"
            )

    def _two_rarefaction_pressure(self) -> float:
        """Star pressure if both waves were rarefactions (Toro eq. 4.46).

        It is exact in that case and an overestimate otherwise, and Newton's
        method on the increasing, concave pressure function converges from
        there, so it serves as the starting guess.
        """
        z = (self.gamma - 1.0) / (2.0 * self.gamma)
        left, right = self._left, self._right
        numerator = (
            left.sound_speed
            + right.sound_speed
            - 0.5 * (self.gamma - 1.0) * self._velocity_jump()
        )
        denominator = left.sound_speed / left.state.pressure**z + (
            right.sound_speed / right.state.pressure**z
        )
        return float((numerator / denominator) ** (1.0 / z))

    def _solve_pressure_star(self, tolerance: float, max_iterations: int) -> float:
        """Newton iteration on f_L(p) + f_R(p) + (u_R - u_L) = 0."""
        pressure = self._two_rarefaction_pressure()
        for _ in range(max_iterations):
            f_left, df_left = self._left.pressure_function(pressure)
            f_right, df_right = self._right.pressure_function(pressure)
            residual = f_left + f_right + self._velocity_jump()
            new_pressure = pressure - residual / (df_left + df_right)
            if new_pressure <= 0.0:
                # Overshoot past zero from above the root: step back halfway,
                # which stays positive and still approaches the root.
                new_pressure = 0.5 * pressure
            change = abs(new_pressure - pressure) / (0.5 * (new_pressure + pressure))
            pressure = new_pressure
            if change <= tolerance:
                return float(pressure)
        raise KilonovaError(
            f"Newton iteration for the star pressure did not converge in "
            f"{max_iterations} iterations"
        )

    def _velocity_star(self, pressure_star: float) -> float:
        """Star velocity from the two pressure functions (Toro eq. 4.9)."""
        f_left, _ = self._left.pressure_function(pressure_star)
        f_right, _ = self._right.pressure_function(pressure_star)
        mean_velocity = 0.5 * (self.left_state.velocity + self.right_state.velocity)
        return float(mean_velocity + 0.5 * (f_right - f_left))

    def sample_similarity(self, xi) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Density, velocity and pressure at similarity coordinates xi = x/t.

        Points exactly on the contact are given the left star state.
        """
        xi = np.asarray(xi, dtype=float)
        density = np.empty_like(xi)
        velocity = np.empty_like(xi)
        pressure = np.empty_like(xi)
        left_of_contact = xi <= self.velocity_star
        self.left_wave.fill(xi, left_of_contact, density, velocity, pressure)
        self.right_wave.fill(xi, ~left_of_contact, density, velocity, pressure)
        return density, velocity, pressure

    def sample(
        self, x, t: float, x0: float = 0.0
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Density, velocity and pressure at positions x and time t >= 0.

        The discontinuity starts at x0 at t = 0; at t = 0 itself the initial
        states are returned (the right state at x == x0).
        """
        if t < 0.0:
            raise ValueError(f"the Riemann solution is defined for t >= 0, got {t}")
        x = np.asarray(x, dtype=float)
        if t == 0.0:
            xi = np.where(x < x0, -np.inf, np.inf)
        else:
            xi = (x - x0) / t
        return self.sample_similarity(xi)

    def internal_energy(self, density, pressure):
        """Specific internal energy of sampled states, for this solver's gamma."""
        return ideal_gas_internal_energy(density, pressure, self.gamma)


def solve(
    left: Tuple[float, float, float],
    right: Tuple[float, float, float],
    gamma: float,
) -> ExactRiemannSolver:
    """Convenience: solve from (density, velocity, pressure) tuples."""
    return ExactRiemannSolver(GasState(*left), GasState(*right), gamma)
