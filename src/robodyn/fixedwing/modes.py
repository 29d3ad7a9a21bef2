"""The five classical modes and static stability.

A mode of eigenvalue λ = σ + iω_d has natural frequency ω_n = |λ|, damping
ζ = −σ/|λ|, period T = 2π/ω_d, time to half amplitude ln 2/(−σ) (stable) or to
double ln 2/σ (unstable), time constant −1/σ. Longitudinal (u, w, q, θ): the
two faster roots are the short period, the two slower the phugoid; lateral
(v, p, r, φ): the complex pair is the Dutch roll, the fast real root the roll
subsidence, the slow one the spiral. A pair of real roots λ1, λ2 is reported as
an overdamped second-order mode, ω_n = √(λ1 λ2), ζ = −(λ1 + λ2)/(2 ω_n).

>>> from robodyn.fixedwing import techpod, trim, linearize
>>> m = modes(linearize(techpod(), trim(techpod(), 13.0)))
>>> list(m)
['short_period', 'phugoid', 'roll', 'spiral', 'dutch_roll']
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError

if TYPE_CHECKING:
    from robodyn.fixedwing.aircraft import Aircraft
    from robodyn.fixedwing.linearize import Linearization
    from robodyn.fixedwing.trim import TrimResult

__all__ = [
    "Mode",
    "Modes",
    "StaticStability",
    "classify_lateral",
    "classify_longitudinal",
    "modes",
    "static_stability",
]


@dataclass(frozen=True, eq=False)
class Mode:
    """One mode: ``eigenvalue`` [1/s] (Im ≥ 0), ω_n [rad/s], ζ [-], times [s]."""

    name: str
    eigenvalue: complex
    natural_frequency: float
    damping: float
    eigenvalues: tuple[complex, ...] = field(repr=False, default=())
    eigenvector: np.ndarray | None = field(repr=False, default=None)

    @property
    def oscillatory(self) -> bool:
        return abs(self.eigenvalue.imag) > 0.0

    @property
    def stable(self) -> bool:
        return all(ev.real < 0 for ev in (self.eigenvalues or (self.eigenvalue,)))

    @property
    def period(self) -> float:
        """2π/ω_d [s] (inf for a real root)."""
        wd = abs(self.eigenvalue.imag)
        return 2 * math.pi / wd if wd > 0 else math.inf

    @property
    def time_to_half(self) -> float:
        """ln 2 / (−σ) [s] of a stable mode, inf otherwise."""
        s = self.eigenvalue.real
        return math.log(2) / -s if s < 0 else math.inf

    @property
    def time_to_double(self) -> float:
        """ln 2 / σ [s] of an unstable mode, inf otherwise."""
        s = self.eigenvalue.real
        return math.log(2) / s if s > 0 else math.inf

    @property
    def time_constant(self) -> float:
        """−1/σ [s] (negative for an unstable mode)."""
        s = self.eigenvalue.real
        return -1.0 / s if s != 0 else math.inf


def _pair_mode(name, lams, vecs=None):
    lams = sorted(lams, key=lambda z: (abs(z.imag) == 0, -z.imag))
    if abs(lams[0].imag) > 1e-12:
        lam = complex(lams[0].real, abs(lams[0].imag))
        wn = abs(lam)
        return Mode(name, lam, wn, -lam.real / wn, tuple(lams), vecs)
    a, b = sorted((lams[0].real, lams[1].real), key=abs)
    prod = a * b
    wn = math.sqrt(abs(prod))
    zeta = -(a + b) / (2 * wn) if prod > 0 else math.nan
    return Mode(name, complex(a, 0.0), wn, zeta, (complex(a), complex(b)), vecs)


def _real_mode(name, lam, vec=None):
    lam = complex(lam.real, 0.0)
    return Mode(name, lam, abs(lam.real), 1.0 if lam.real < 0 else -1.0, (lam,), vec)


def classify_longitudinal(A: ArrayLike) -> dict[str, Mode]:
    """Short period and phugoid of a 4×4 longitudinal A (u, w, q, θ) or (V, α, q, θ).

    >>> A = [[-0.045, 0.036, 0, -32.2], [-0.369, -2.02, 176, 0],
    ...      [0.0019, -0.0397, -2.948, 0], [0, 0, 1, 0]]
    >>> m = classify_longitudinal(A)
    >>> round(m["phugoid"].natural_frequency, 3)
    0.214
    """
    A = np.asarray(A, dtype=float)
    if A.shape != (4, 4):
        raise InputError(f"longitudinal A must be 4x4, got {A.shape}")
    ev, vec = np.linalg.eig(A)
    order = np.argsort(np.abs(ev))
    ev, vec = ev[order], vec[:, order]
    return {"short_period": _pair_mode("short_period", list(ev[2:]), vec[:, 2]),
            "phugoid": _pair_mode("phugoid", list(ev[:2]), vec[:, 0])}


def classify_lateral(A: ArrayLike) -> dict[str, Mode]:
    """Roll subsidence, spiral and Dutch roll of a 4×4 lateral A (v or β, p, r, φ).

    >>> A = [[-0.254 / 1, 0, -1, 0.183], [-15.98, -8.40, 2.19, 0], [4.50, -0.35, -0.76, 0],
    ...      [0, 1, 0, 0]]
    >>> m = classify_lateral(A)
    >>> m["dutch_roll"].oscillatory, m["roll"].eigenvalue.real < m["spiral"].eigenvalue.real
    (True, True)
    """
    A = np.asarray(A, dtype=float)
    if A.shape != (4, 4):
        raise InputError(f"lateral A must be 4x4, got {A.shape}")
    ev, vec = np.linalg.eig(A)
    cplx = [i for i in range(4) if abs(ev[i].imag) > 1e-12]
    real = [i for i in range(4) if abs(ev[i].imag) <= 1e-12]
    out: dict[str, Mode] = {}
    if len(cplx) == 2:
        real.sort(key=lambda i: -abs(ev[i].real))
        out["roll"] = _real_mode("roll", ev[real[0]], vec[:, real[0]])
        out["spiral"] = _real_mode("spiral", ev[real[1]], vec[:, real[1]])
        out["dutch_roll"] = _pair_mode("dutch_roll", [ev[i] for i in cplx], vec[:, cplx[0]])
    elif len(cplx) == 4:
        # a coupled roll-spiral ("lateral phugoid") pair and the Dutch roll: the Dutch roll
        # is the pair whose eigenvector has more sideslip relative to roll angle
        pairs = sorted({tuple(sorted((i, j))) for i in cplx for j in cplx
                        if i != j and abs(ev[i] - np.conj(ev[j])) < 1e-9})
        ratio = [abs(vec[0, p[0]]) / (abs(vec[3, p[0]]) + 1e-300) for p in pairs]
        dr, rs = (pairs[0], pairs[1]) if ratio[0] > ratio[1] else (pairs[1], pairs[0])
        out["dutch_roll"] = _pair_mode("dutch_roll", [ev[i] for i in dr], vec[:, dr[0]])
        m = _pair_mode("roll_spiral", [ev[i] for i in rs], vec[:, rs[0]])
        out["roll"] = out["spiral"] = m
    else:
        idx = sorted(range(4), key=lambda i: abs(ev[i]))
        out["roll"] = _real_mode("roll", ev[idx[3]], vec[:, idx[3]])
        out["spiral"] = _real_mode("spiral", ev[idx[0]], vec[:, idx[0]])
        out["dutch_roll"] = _pair_mode("dutch_roll", [ev[idx[1]], ev[idx[2]]], vec[:, idx[1]])
    return {k: out[k] for k in ("roll", "spiral", "dutch_roll")}


class Modes(Mapping):
    """The named modes; ``m["phugoid"]`` or ``m.phugoid``; ``table()`` prints them."""

    def __init__(self, items: dict[str, Mode]) -> None:
        self._m = dict(items)

    def __getitem__(self, k: str) -> Mode:
        try:
            return self._m[k]
        except KeyError:
            raise KeyError(f"no mode {k!r}; modes are {list(self._m)}") from None

    def __getattr__(self, k: str) -> Mode:
        if k.startswith("_"):
            raise AttributeError(k)
        try:
            return self._m[k]
        except KeyError:
            raise AttributeError(f"no mode {k!r}; modes are {list(self._m)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._m)

    def __len__(self) -> int:
        return len(self._m)

    def table(self) -> str:
        """A fixed-width text table of the modes."""
        head = (f"{'mode':<13}{'eigenvalue [1/s]':>22}{'ωn [rad/s]':>12}{'ζ':>9}"
                f"{'period [s]':>12}{'t½ / t2 [s]':>13}")
        lines = [head]
        for m in self._m.values():
            lam = m.eigenvalue
            ev = f"{lam.real:+.4f}{lam.imag:+.4f}j" if m.oscillatory else f"{lam.real:+.4f}"
            t = m.time_to_half if lam.real < 0 else m.time_to_double
            tag = "" if lam.real < 0 else " (x2)"
            per = f"{m.period:.3f}" if math.isfinite(m.period) else "-"
            lines.append(f"{m.name:<13}{ev:>22}{m.natural_frequency:>12.4f}{m.damping:>9.4f}"
                         f"{per:>12}{t:>9.3f}{tag}")
        return "\n".join(lines)


def modes(model: Linearization | Aircraft, trim_result: TrimResult | None = None) -> Modes:
    """The five modes of a :class:`Linearization`, or of an aircraft at ``trim_result``.

    >>> from robodyn.fixedwing import techpod, trim
    >>> m = modes(techpod(), trim(techpod(), 13.0))
    >>> m.short_period.damping > 0.5 and m.roll.eigenvalue.real < 0
    True
    """
    from robodyn.fixedwing.linearize import Linearization, linearize

    if not isinstance(model, Linearization):
        if trim_result is None:
            raise InputError("modes(aircraft, trim_result) needs a trim result")
        model = linearize(model, trim_result)
    out = classify_longitudinal(model.longitudinal.A)
    out.update(classify_lateral(model.lateral.A))
    return Modes(out)


@dataclass(frozen=True)
class StaticStability:
    """C_Lα, C_mα [1/rad], C_nβ, C_lβ [1/rad] at the trim; static margin SM = −C_mα/C_Lα
    [fraction of chord]; neutral point x_np − x_cg = −SM c [m] (negative: aft of the CG)."""

    C_L_alpha: float
    C_m_alpha: float
    C_n_beta: float
    C_l_beta: float
    static_margin: float
    neutral_point: float


def static_stability(aircraft: Aircraft, trim_result: TrimResult,
                     step: float = 1e-6) -> StaticStability:
    """Static stability derivatives of the aero model at the trim (central differences).

    Moment derivatives are in the model's own axes (body axes for the Techpod).

    >>> from robodyn.fixedwing import techpod, trim
    >>> s = static_stability(techpod(), trim(techpod(), 13.0))
    >>> round(s.C_n_beta, 6), round(s.C_l_beta, 6)
    (0.042987, -0.015419)
    """
    a0 = trim_result.alpha
    da, de, dr = aircraft.deflections(trim_result.inputs)

    def c(alpha, beta):
        return np.real(np.array(aircraft.aero(alpha, beta, 0, 0, 0, da, de, dr), dtype=complex))

    dA = (c(a0 + step, 0.0) - c(a0 - step, 0.0)) / (2 * step)
    dB = (c(a0, step) - c(a0, -step)) / (2 * step)
    sm = -dA[4] / dA[2]
    return StaticStability(float(dA[2]), float(dA[4]), float(dB[5]), float(dB[3]),
                           float(sm), float(-sm * aircraft.chord))
