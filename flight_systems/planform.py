"""Wing planform: spanwise chord distribution and blade-element discretisation.

The chord distribution is Ellington's (1984, *Phil. Trans. R. Soc. B* 305:17, part II)
beta-function parametrisation, ``c(r̂) = (S/R) r̂^(p-1) (1-r̂)^(q-1) / B(p, q)``, whose
shape parameters ``p, q`` are solved so that the planform has exactly the published
non-dimensional second and third moments of area r̂2, r̂3 (Ellington's definitions:
``r̂k^k = ∫ c r^k dr / (S R^k)``). Elements are equally spaced along the span
(Ingersoll & Lentink 2018, Methods: 100 elements along the midline).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, special

from .validation import require_int_at_least, require_positive, require_range


def _beta_shape_for_moments(r2: float, r3: float) -> tuple[float, float]:
    """Solve Ellington's beta shape parameters (p, q) for given r̂2, r̂3.

    With s = p + q the beta moments give r̂2² = p(p+1)/(s(s+1)) and
    r̂3³ = r̂2² (p+2)/(s+2); eliminate p with the second and solve the first for s.
    """
    ratio = r3 ** 3 / r2 ** 2  # (p+2)/(s+2)

    def p_of(s):
        return ratio * (s + 2.0) - 2.0

    def residual(s):
        p = p_of(s)
        return p * (p + 1.0) - r2 ** 2 * s * (s + 1.0)

    # p > 0 requires s > 2/ratio - 2; q = s - p > 0 requires s(1-ratio) > 2 ratio - 2 (always
    # true for ratio < 1). Scan for a bracket.
    s_lo = max(2.0 / ratio - 2.0, 0.0) + 1e-9
    grid = np.geomspace(s_lo, 1e4, 4000)
    vals = np.array([residual(s) for s in grid])
    sign_change = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    for i in sign_change:
        s = optimize.brentq(residual, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15)
        p = p_of(s)
        q = s - p
        if p > 0 and q > 0:
            return float(p), float(q)
    raise ValueError(
        f"second and third moments of area r2 = {r2!r}, r3 = {r3!r} are not allowed: no "
        "beta-function planform has them (need r2 < r3 < 1 with a realisable shape)")


@dataclass(frozen=True)
class WingPlanform:
    """Planform of one wing.

    length: wing length R, shoulder (rotation origin) to tip [m]
    area: planform area S of one wing [m^2]
    r2: non-dimensional second moment of area r̂2 [-]
    r3: non-dimensional third moment of area r̂3 [-]
    """

    length: float
    area: float
    r2: float
    r3: float
    shape: tuple[float, float] = field(init=False, repr=False)

    def __post_init__(self):
        require_positive("wing_length", self.length, "m")
        require_positive("wing_area", self.area, "m^2")
        require_range("r2", self.r2, 0.0, 1.0, low_open=True, high_open=True)
        require_range("r3", self.r3, 0.0, 1.0, low_open=True, high_open=True)
        if not self.r3 > self.r2:
            raise ValueError(
                f"r3 = {self.r3!r} is not allowed: the third moment of area must exceed "
                f"the second (r2 = {self.r2!r})")
        object.__setattr__(self, "shape", _beta_shape_for_moments(self.r2, self.r3))

    @property
    def mean_chord(self) -> float:
        """S / R [m]."""
        return self.area / self.length

    def chord(self, r_hat) -> np.ndarray:
        """Chord c at non-dimensional radius r̂ = r/R in (0, 1) [m]."""
        p, q = self.shape
        r_hat = np.asarray(r_hat, dtype=float)
        return self.mean_chord * np.exp(
            (p - 1.0) * np.log(r_hat) + (q - 1.0) * np.log1p(-r_hat) - special.betaln(p, q))

    def elements(self, n: int) -> "BladeElements":
        """Discretise into ``n`` equal-width elements (midpoint rule in area).

        Each element's chord is its strip area divided by its width, so the element
        areas add up to S exactly and the spanwise moments converge as 1/n².
        """
        n = require_int_at_least("blade_elements_per_wing", n, 1)
        p, q = self.shape
        edges = np.linspace(0.0, 1.0, n + 1)
        strip_area = self.area * np.diff(special.betainc(p, q, edges))
        dr = self.length / n
        r = 0.5 * (edges[:-1] + edges[1:]) * self.length
        return BladeElements(radius=r, chord=strip_area / dr, width=np.full(n, dr),
                             length=self.length)


@dataclass(frozen=True)
class BladeElements:
    """Blade elements of one wing.

    radius: element midpoint distance from the shoulder along the span, shape (N,) [m]
    chord: element chord, shape (N,) [m]
    width: element width Δr, shape (N,) [m]
    length: wing length R [m]
    """

    radius: np.ndarray
    chord: np.ndarray
    width: np.ndarray
    length: float

    @property
    def count(self) -> int:
        return int(self.radius.size)

    def moment_of_area(self, k: int) -> float:
        """Non-dimensional k-th moment of area r̂k of the discretised wing [-]."""
        area = np.sum(self.chord * self.width)
        return float((np.sum(self.chord * self.width * self.radius ** k)
                      / (area * self.length ** k)) ** (1.0 / k))
