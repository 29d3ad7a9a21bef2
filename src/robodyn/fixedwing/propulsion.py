"""Propulsion: thrust along the body x axis as a function of throttle δt, airspeed V and ρ.

A propulsion model is any callable ``thrust(throttle, airspeed, rho) -> T`` [N].
:class:`QuadraticThrust` covers the usual closed forms, all quadratic in (δt, V):

T = (ρ/ρ_ref)^s (k_t δt + k_tt δt² + k_tv δt V + k_vv V²)

- constant-thrust motor (the course's Techpod): T = T_max δt;
- Beard & McLain's motor/propeller: T = ½ ρ S_prop C_prop ((k_motor δt)² − V²);
- a fixed-pitch propeller with C_T(J) = C_T0 + C_T1 J + C_T2 J², J = V/(n D),
  n = n_max δt: T = ρ n² D⁴ C_T(J).

>>> QuadraticThrust.constant(14.721734)(0.5, 13.0, 1.225)
7.360867
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robodyn._typing import ArrayLike

__all__ = ["Propulsion", "QuadraticThrust"]


class Propulsion:
    """Protocol-like base: ``thrust(throttle, airspeed, rho) -> T`` [N]."""

    def __call__(self, throttle, airspeed, rho):  # pragma: no cover - interface
        raise NotImplementedError


@dataclass(frozen=True)
class QuadraticThrust(Propulsion):
    """T = (ρ/ρ_ref)^s (k_t δt + k_tt δt² + k_tv δt V + k_vv V²) [N].

    ``k_t`` [N], ``k_tt`` [N], ``k_tv`` [N s/m], ``k_vv`` [N s²/m²],
    ``density_exponent`` s (0 or 1), ``rho_ref`` [kg/m³].
    """

    k_t: float = 0.0
    k_tt: float = 0.0
    k_tv: float = 0.0
    k_vv: float = 0.0
    density_exponent: float = 0.0
    rho_ref: float = 1.225

    def __call__(self, throttle, airspeed, rho):
        d, V = throttle, airspeed
        T = self.k_t * d + self.k_tt * d * d + self.k_tv * d * V + self.k_vv * V * V
        if self.density_exponent:
            T = T * (rho / self.rho_ref) ** self.density_exponent
        return T

    @classmethod
    def constant(cls, max_thrust: float) -> QuadraticThrust:
        """T = T_max δt, independent of airspeed and density.

        >>> QuadraticThrust.constant(10.0)(1.0, 30.0, 0.5)
        10.0
        """
        return cls(k_t=float(max_thrust))

    @classmethod
    def beard(cls, prop_area: float, c_prop: float, k_motor: float,
              rho_ref: float) -> QuadraticThrust:
        """T = ½ ρ S_prop C_prop ((k_motor δt)² − V²) (Beard & McLain 2012, eq. 4.18).

        >>> round(QuadraticThrust.beard(0.2027, 1.0, 80.0, 1.2682)(1.0, 0.0, 1.2682), 2)
        822.61
        """
        h = 0.5 * rho_ref * prop_area * c_prop
        return cls(k_tt=h * k_motor**2, k_vv=-h, density_exponent=1.0, rho_ref=rho_ref)

    @classmethod
    def propeller(cls, diameter: float, max_rev_per_s: float, ct: ArrayLike,
                  rho_ref: float = 1.225) -> QuadraticThrust:
        """T = ρ n² D⁴ (C_T0 + C_T1 J + C_T2 J²), J = V/(n D), n = n_max δt [rev/s].

        >>> p = QuadraticThrust.propeller(0.3, 150.0, (0.1, -0.1, 0.0))
        >>> round(p(1.0, 0.0, 1.225), 3)    # static: ρ n² D⁴ C_T0
        22.326
        """
        c0, c1, c2 = (float(c) for c in ct)
        D, n = float(diameter), float(max_rev_per_s)
        return cls(k_tt=rho_ref * D**4 * c0 * n * n, k_tv=rho_ref * D**3 * c1 * n,
                   k_vv=rho_ref * D**2 * c2, density_exponent=1.0, rho_ref=rho_ref)

    def kernel_params(self) -> np.ndarray:
        """(k_t, k_tt, k_tv, k_vv, s, ρ_ref) for the compiled kernel.

        >>> float(QuadraticThrust.constant(2.0).kernel_params()[0])
        2.0
        """
        return np.array([self.k_t, self.k_tt, self.k_tv, self.k_vv,
                         self.density_exponent, self.rho_ref])
