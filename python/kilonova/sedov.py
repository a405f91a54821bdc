"""Exact Sedov-Taylor point-blast solution for an ideal gas.

A blast wave is the standard test of how an SPH code captures a strong
spherical shock and conserves energy, and judging a run needs the exact
profiles behind the shock, not only the shock radius.  This module evaluates
the similarity solution of Kamm & Timmes (2007, LA-UR-07-2849) in the
standard case: uniform ambient density (their omega = 0), zero ambient
pressure, planar (d = 1), cylindrical (d = 2) or spherical (d = 3) geometry.

The solution is parametric in a variable v on (v0, v2]: radius and flow
variables are closed-form powers of four linear functions x1..x4 of v.  Two
numerical steps remain, both done here with care for the end v -> v0 (the
blast centre), where x2 -> 0:

* the radius lambda(v) is inverted by bisection in t = v - v0, on a
  logarithmic scale, with x2 = b c t written without the cancelling
  difference c v - 1;
* the energy integrals have an algebraic singularity t^(p - 1) at t = 0,
  which is integrated exactly by quadrature with that weight (QUADPACK's
  QAWS, via scipy.integrate.quad) rather than approximated.

Energy conventions.  ``energy`` E is the blast energy of the whole flow: in
3D the total energy, in 2D the energy per unit length of the line source, in
1D the energy per unit area of the plane source, counting both sides x < 0
and x > 0.  ``alpha`` is Kamm & Timmes' energy integral, E = alpha rho0
R^(d+2) / t^2 in 2D and 3D; in 1D their alpha counts only the side x > 0,
so there E / 2 = alpha rho0 R^3 / t^2.  ``xi0`` = alpha^(-1/(d+2)) is the
constant in R = xi0 (E' t^2 / rho0)^(1/(d+2)) with E' = E (2D, 3D) or
E / 2 (1D).
"""

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np
from scipy import integrate

from .errors import KilonovaError

PLANAR, CYLINDRICAL, SPHERICAL = 1, 2, 3
_GEOMETRY_NAMES = {PLANAR: "planar", CYLINDRICAL: "cylindrical", SPHERICAL: "spherical"}

# Relative distance of gamma from the special values where the standard
# branch's formulas are 0/0 (see _check_standard_case).
_SPECIAL_CASE_TOLERANCE = 1e-6
_BISECTION_STEPS = 200
_QUADRATURE_TOLERANCE = 1e-13


@dataclass(frozen=True)
class PostShockState:
    """Density, radial velocity and pressure just behind the shock."""

    density: float
    velocity: float
    pressure: float


@dataclass(frozen=True)
class _Constants:
    """Kamm & Timmes' constants and exponents of the standard case (omega = 0).

    Names follow REFERENCES section 2: ``a, b, c, d, e`` the coefficients of
    the linear functions x1..x4, ``a0..a5`` their exponents; ``v0, v2,
    v_star`` the ends of the parameter range and the vacuum threshold.
    """

    j: int
    gamma: float
    v0: float
    v2: float
    v_star: float
    a: float
    b: float
    c: float
    d: float
    e: float
    a0: float
    a1: float
    a2: float
    a3: float
    a4: float
    a5: float

    @classmethod
    def standard(cls, j: int, gamma: float) -> "_Constants":
        g = gamma
        xg2 = j + 2.0
        a2 = -(g - 1.0) / (2.0 * (g - 1.0) + j)
        a1 = (xg2 * g / (2.0 + j * (g - 1.0))) * (
            2.0 * j * (2.0 - g) / (g * xg2**2) - a2
        )
        return cls(
            j=j,
            gamma=g,
            v0=2.0 / (xg2 * g),
            v2=4.0 / (xg2 * (g + 1.0)),
            v_star=2.0 / ((g - 1.0) * j + 2.0),
            a=xg2 * (g + 1.0) / 4.0,
            b=(g + 1.0) / (g - 1.0),
            c=xg2 * g / 2.0,
            d=xg2 * (g + 1.0) / (xg2 * (g + 1.0) - 2.0 * (2.0 + j * (g - 1.0))),
            e=(2.0 + j * (g - 1.0)) / 2.0,
            a0=2.0 / xg2,
            a1=a1,
            a2=a2,
            a3=j / (2.0 * (g - 1.0) + j),
            a4=xg2 * a1 / (2.0 - g),
            a5=-2.0 / (2.0 - g),
        )


def _check_standard_case(j: int, gamma: float) -> None:
    """Refuse the cases whose solution is not the standard parametric one.

    v2 = v* (gamma = (3j - 2)/(j - 2), i.e. 7 in 3D) is Kamm & Timmes'
    singular case, where x3 vanishes at the shock; v2 > v* (gamma > 7 in 3D)
    is the vacuum case with an evacuated core.  gamma = 2 makes j(2 - gamma)
    = 0, their special case omega = omega3: exponents a4 and a5 diverge and
    x3^a4 x4^a5 tends to an exponential, which needs its own formulas (gamma
    just off 2 is fine: the solution is continuous through it).
    """
    xg2 = j + 2.0
    v2 = 4.0 / (xg2 * (gamma + 1.0))
    v_star = 2.0 / ((gamma - 1.0) * j + 2.0)
    if math.isclose(v2, v_star, rel_tol=_SPECIAL_CASE_TOLERANCE):
        raise KilonovaError(
            f"Sedov solution for d = {j}, gamma = {gamma:g} is Kamm & Timmes' singular "
            "case v2 = v*, which is not implemented"
        )
    if v2 > v_star:
        raise KilonovaError(
            f"Sedov solution for d = {j}, gamma = {gamma:g} is Kamm & Timmes' vacuum "
            f"case v2 > v* ({v2:.6g} > {v_star:.6g}), which is not implemented"
        )
    if abs(2.0 - gamma) < _SPECIAL_CASE_TOLERANCE:
        raise KilonovaError(
            "Sedov solution for gamma = 2 is Kamm & Timmes' special case "
            "omega = omega3 = j (2 - gamma), which is not implemented"
        )


class SedovSolution:
    """Exact Sedov-Taylor blast wave in d = 1, 2 or 3 dimensions.

    ``energy`` is the blast energy (see the module docstring for what it
    means in 1D and 2D), ``density`` the uniform ambient density rho0 and
    ``ambient_pressure`` the pressure reported outside the shock.  The
    solution inside is the strong-shock one, exact for zero ambient pressure;
    a small ambient pressure only changes what is reported ahead of the shock.

    Attributes: ``alpha`` (Kamm & Timmes' energy integral), ``xi0``, and the
    dimensionless constants of the parametrisation.
    """

    def __init__(
        self,
        dimension: int,
        gamma: float,
        energy: float = 1.0,
        density: float = 1.0,
        ambient_pressure: float = 0.0,
    ):
        if dimension not in _GEOMETRY_NAMES:
            raise KilonovaError(f"Sedov dimension must be 1, 2 or 3, got {dimension}")
        if not gamma > 1.0:
            raise KilonovaError(f"gamma must exceed 1, got {gamma}")
        if not (energy > 0.0 and density > 0.0):
            raise KilonovaError(
                f"Sedov energy and density must be positive, got {energy} and {density}"
            )
        if not ambient_pressure >= 0.0:
            raise KilonovaError(f"ambient pressure must be >= 0, got {ambient_pressure}")
        _check_standard_case(dimension, gamma)

        self.dimension = int(dimension)
        self.gamma = float(gamma)
        self.energy = float(energy)
        self.density = float(density)
        self.ambient_pressure = float(ambient_pressure)
        self._k = _Constants.standard(self.dimension, self.gamma)
        self.alpha = self._energy_integral()
        self.xi0 = self.alpha ** (-1.0 / (self.dimension + 2.0))

    @property
    def geometry(self) -> str:
        return _GEOMETRY_NAMES[self.dimension]

    @property
    def kamm_energy(self) -> float:
        """The energy that Kamm & Timmes' alpha refers to: E/2 in 1D, else E."""
        return 0.5 * self.energy if self.dimension == PLANAR else self.energy

    # -- Shock position and jump -------------------------------------------

    def shock_radius(self, t):
        """R(t) = xi0 (E' t^2 / rho0)^(1/(d+2)); R(0) = 0."""
        t = _check_time(t)
        return self.xi0 * (self.kamm_energy * t**2 / self.density) ** (
            1.0 / (self.dimension + 2.0)
        )

    def shock_speed(self, t):
        """dR/dt = 2R / ((d+2) t), for t > 0."""
        t = _check_time(t, allow_zero=False)
        return 2.0 * self.shock_radius(t) / ((self.dimension + 2.0) * t)

    def post_shock(self, t) -> PostShockState:
        """Strong-shock Rankine-Hugoniot state behind the shock at time t > 0."""
        speed = self.shock_speed(t)
        g = self.gamma
        return PostShockState(
            density=self.density * (g + 1.0) / (g - 1.0),
            velocity=2.0 * speed / (g + 1.0),
            pressure=2.0 * self.density * speed**2 / (g + 1.0),
        )

    # -- Similarity profiles -----------------------------------------------

    def similarity_profiles(self, lam) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """rho/rho2, u/u2 and p/p2 at lambda = r/R in [0, 1].

        At lambda = 0 the limits v -> v0 are returned: zero density and
        velocity and the finite central pressure.
        """
        lam = np.asarray(lam, dtype=float)
        if np.any(~np.isfinite(lam)) or np.any((lam < 0.0) | (lam > 1.0)):
            raise ValueError("similarity_profiles needs 0 <= lambda <= 1")
        log_t = self._invert_lambda(lam)
        return self._ratios(log_t)

    def profiles(self, r, t) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Density, radial velocity and pressure at radii r >= 0 and time t > 0.

        Inside the shock (r <= R) the similarity solution; outside, the
        ambient gas at rest with the ambient density and pressure.
        """
        r = np.asarray(r, dtype=float)
        if np.any(~np.isfinite(r)) or np.any(r < 0.0):
            raise ValueError("Sedov profiles need finite radii r >= 0")
        radius = self.shock_radius(_check_time(t, allow_zero=False))
        jump = self.post_shock(t)

        density = np.full(r.shape, self.density)
        velocity = np.zeros(r.shape)
        pressure = np.full(r.shape, self.ambient_pressure)
        inside = r <= radius
        if np.any(inside):
            rho, u, p = self.similarity_profiles(r[inside] / radius)
            density[inside] = jump.density * rho
            velocity[inside] = jump.velocity * u
            pressure[inside] = jump.pressure * p
        return density, velocity, pressure

    # -- Parametric solution in t = v - v0 --------------------------------

    def _logs_of_x(self, log_t):
        """ln x1 .. ln x4 as functions of ln t, t = v - v0.

        x2 = b (c v - 1) = b c t exactly, because c v0 = 1; using ln t as the
        variable keeps every t > 0 representable, down to the tiny t that
        correspond to the blast centre when gamma is close to 1.
        """
        k = self._k
        t = np.exp(log_t)
        v = k.v0 + t
        return (
            np.log(k.a * v),
            math.log(k.b * k.c) + log_t,
            np.log(k.d * (1.0 - k.e * v)),
            np.log(k.b * (1.0 - 0.5 * (k.j + 2.0) * v)),
        )

    def _log_ratios(self, log_t):
        """ln lambda, ln(rho/rho2), ln(u/u2), ln(p/p2) at ln t (REFERENCES step 3)."""
        k = self._k
        ln1, ln2, ln3, ln4 = self._logs_of_x(log_t)
        log_lambda = -k.a0 * ln1 - k.a2 * ln2 - k.a1 * ln3
        log_density = k.a3 * ln2 + k.a4 * ln3 + k.a5 * ln4
        log_velocity = ln1 + log_lambda
        log_pressure = k.a0 * k.j * ln1 + (k.a4 - 2.0 * k.a1) * ln3 + (1.0 + k.a5) * ln4
        return log_lambda, log_density, log_velocity, log_pressure

    def _log_lambda(self, log_t):
        """ln lambda alone: the bisection's function, so kept cheap."""
        k = self._k
        t = np.exp(log_t)
        v = k.v0 + t
        return (
            -k.a0 * np.log(k.a * v)
            - k.a2 * (math.log(k.b * k.c) + log_t)
            - k.a1 * np.log(k.d * (1.0 - k.e * v))
        )

    def _ratios(self, log_t):
        """rho/rho2, u/u2, p/p2 at ln t; ln t = -inf (the centre) gives the limits.

        At the centre the density and velocity vanish and the pressure tends
        to its finite value at v = v0, where x1, x3 and x4 are regular.
        """
        log_t = np.asarray(log_t, dtype=float)
        centre = np.isneginf(log_t)
        # Evaluate the centre at the shock instead (any valid t), then overwrite.
        _, log_density, log_velocity, log_pressure = self._log_ratios(
            np.where(centre, math.log(self._k.v2 - self._k.v0), log_t)
        )
        density = np.where(centre, 0.0, np.exp(log_density))
        velocity = np.where(centre, 0.0, np.exp(log_velocity))
        pressure = np.where(centre, self._central_pressure_ratio(), np.exp(log_pressure))
        return density, velocity, pressure

    def _central_pressure_ratio(self) -> float:
        """p/p2 at the centre: the pressure formula at v = v0 (x2 does not enter)."""
        k = self._k
        ln1, _, ln3, ln4 = self._logs_of_x(-np.inf)
        return float(np.exp(k.a0 * k.j * ln1 + (k.a4 - 2.0 * k.a1) * ln3 + (1.0 + k.a5) * ln4))

    def _invert_lambda(self, lam):
        """ln t with lambda(t) = lam, by bisection on ln t (vectorised).

        lambda increases monotonically from 0 at t = 0 to 1 at t = v2 - v0.
        The lower end of the bracket is pushed down until it lies below every
        target; at small t, ln lambda ~ -a2 ln t, so this takes few steps.
        lam = 0 gives ln t = -inf, lam = 1 the upper end exactly.
        """
        k = self._k
        lam = np.asarray(lam, dtype=float)
        log_t = np.full(lam.shape, -np.inf)
        positive = lam > 0.0
        if not np.any(positive):
            return log_t
        target = np.log(lam[positive])
        upper = np.full(target.shape, math.log(k.v2 - k.v0))
        lower = upper - 1.0
        for _ in range(_BISECTION_STEPS):
            too_high = self._log_lambda(lower) > target
            if not np.any(too_high):
                break
            lower[too_high] -= 2.0 * (upper[too_high] - lower[too_high])
        else:
            raise KilonovaError("Sedov: could not bracket lambda(v) near the centre")
        resolution = 4.0 * np.finfo(float).eps * np.maximum(1.0, np.abs(lower))
        for _ in range(_BISECTION_STEPS):
            middle = 0.5 * (lower + upper)
            below = self._log_lambda(middle) < target
            lower = np.where(below, middle, lower)
            upper = np.where(below, upper, middle)
            if np.all(upper - lower <= resolution):
                break
        log_t[positive] = 0.5 * (lower + upper)
        log_t[lam >= 1.0] = math.log(k.v2 - k.v0)
        return log_t

    # -- Energy integral ----------------------------------------------------

    def _energy_integral(self) -> float:
        """Kamm & Timmes' alpha = (j - 1) pi (J1 + 2 J2/(gamma - 1)) (j = 2, 3),
        alpha = J1/2 + J2/(gamma - 1) (j = 1, the side x > 0 only).

        Both integrands behave as t^(p - 1) times a smooth function as
        t -> 0 (lambda ~ t^(-a2), rho/rho2 ~ t^a3), with p > 0.  The factor
        t^(p - 1) is passed to quad as an algebraic weight, so what remains
        to be integrated is smooth on the closed interval.
        """
        k = self._k
        g, j = self.gamma, k.j
        p_kinetic = -k.a2 * (j + 2.0) + k.a3
        p_thermal = -k.a2 * j
        j1 = self._weighted_integral(self._kinetic_integrand, p_kinetic)
        j2 = self._weighted_integral(self._thermal_integrand, p_thermal)
        if j == PLANAR:
            return float(0.5 * j1 + j2 / (g - 1.0))
        return float((j - 1.0) * math.pi * (j1 + 2.0 * j2 / (g - 1.0)))

    def _weighted_integral(self, integrand, power: float) -> float:
        """Integral over t in (0, v2 - v0] of integrand(t), which ~ t^(power - 1).

        The smooth part integrand(t) / t^(power - 1) is computed in logs, so
        it stays finite at t -> 0 where both factors under- or overflow.
        """
        k = self._k
        upper = k.v2 - k.v0

        def smooth(t):
            if t <= 0.0:
                t = 1e-300 * upper
            log_t = math.log(t)
            return math.exp(integrand(log_t) - (power - 1.0) * log_t)

        value, _ = integrate.quad(
            smooth,
            0.0,
            upper,
            weight="alg",
            wvar=(power - 1.0, 0.0),
            epsabs=0.0,
            epsrel=_QUADRATURE_TOLERANCE,
            limit=200,
        )
        return value

    def _log_dlambda_dv(self, log_t) -> float:
        """ln(d lambda/dv) = ln lambda + ln(-a0/v - a2/t + a1 d e/x3)."""
        k = self._k
        t = math.exp(log_t)
        v = k.v0 + t
        x3 = k.d * (1.0 - k.e * v)
        # -a2/t dominates near t = 0: factor it out to keep the sum finite.
        bracket = -k.a2 + t * (-k.a0 / v + k.a1 * k.d * k.e / x3)
        return float(self._log_lambda(log_t)) + math.log(bracket) - log_t

    def _kinetic_integrand(self, log_t) -> float:
        """ln of (d lambda/dv) lambda^(j+1) b (rho/rho2) v^2 (J1)."""
        k = self._k
        log_lambda, log_density, _, _ = self._log_ratios(log_t)
        v = k.v0 + math.exp(log_t)
        return float(
            self._log_dlambda_dv(log_t)
            + (k.j + 1.0) * log_lambda
            + log_density
            + math.log(k.b * v**2)
        )

    def _thermal_integrand(self, log_t) -> float:
        """ln of (d lambda/dv) lambda^(j-1) (p/p2) 8/((j+2)^2 (gamma+1)) (J2)."""
        k = self._k
        log_lambda, _, _, log_pressure = self._log_ratios(log_t)
        return float(
            self._log_dlambda_dv(log_t)
            + (k.j - 1.0) * log_lambda
            + log_pressure
            + math.log(8.0 / ((k.j + 2.0) ** 2 * (self.gamma + 1.0)))
        )


def _check_time(t, allow_zero: bool = True) -> float:
    t = float(t)
    if not (t > 0.0 or (allow_zero and t == 0.0)) or not math.isfinite(t):
        requirement = "t >= 0" if allow_zero else "t > 0"
        raise ValueError(f"the Sedov solution needs {requirement}, got {t}")
    return t
