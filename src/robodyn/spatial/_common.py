"""Shared helpers of robodyn.spatial: argument checks and small constant tables (private)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from robodyn._checks import as_array
from robodyn.errors import (
    InputError,
    NonFiniteError,
    NotOnManifoldError,
    ShapeError,
    SingularityError,
)

ROT_TOL = 1e-6  # default tolerance on max |C^T C - I| for rotation-matrix arguments
QUAT_ZERO = 1e-10  # quaternions with a smaller norm are rejected as zero
QUAT_HUGE = 1e150  # quaternions with a larger norm are rejected (|ξ|² would overflow)
ROTVEC_MAX = 1e15  # rotation angles beyond this [rad] are rejected: at |θ| = 1e15 adjacent
# float64 angles differ by 0.125 rad, so the rotation they name is not defined
_I3 = np.eye(3)
_I3_FLAT = _I3.reshape(9)

# [v]x = v @ SKEW_MAP (9 entries, row major)
SKEW_MAP = np.zeros((3, 9))
for _k, (_i, _j) in enumerate(((2, 1), (0, 2), (1, 0))):
    SKEW_MAP[_k, 3 * _i + _j] = 1.0
    SKEW_MAP[_k, 3 * _j + _i] = -1.0


def choice(value: str, name: str, options: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``options``; else raise InputError listing them."""
    opts = tuple(options)
    if isinstance(value, str) and value in opts:
        return value
    raise InputError(f"unknown {name} {value!r}; choose one of: {', '.join(opts)}")


def frame_arg(frame: str) -> bool:
    """True for the body frame, False for the world frame."""
    return choice(frame, "frame", ("world", "body")) == "body"


def det3(C: np.ndarray) -> np.ndarray:
    """Determinant of (..., 3, 3) matrices as r0 . (r1 x r2), elementwise (fast for batches)."""
    r1, r2 = C[..., 1, :], C[..., 2, :]
    cr = r1[..., [1, 2, 0]] * r2[..., [2, 0, 1]] - r1[..., [2, 0, 1]] * r2[..., [1, 2, 0]]
    return np.einsum("...i,...i->...", C[..., 0, :], cr)


def rotation_deviation(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (max |C^T C - I| per matrix, det C) for (..., 3, 3) matrices."""
    G = np.matmul(np.swapaxes(C, -1, -2), C)
    dev = np.abs(G.reshape((*G.shape[:-2], 9)) - _I3_FLAT).max(axis=-1)
    return dev, det3(C)


def rotmat_arg(C, name: str, check: bool = True, tol: float = ROT_TOL) -> np.ndarray:
    """Validate a (..., 3, 3) rotation-matrix argument (NotOnManifoldError if not in SO(3))."""
    C = as_array(C, name, (3, 3))
    if check and C.ndim == 2:  # one matrix: plain float arithmetic is far cheaper
        a, b, c, d, e, f, g, h, i = C.ravel().tolist()
        dev = max(
            abs(a * a + d * d + g * g - 1.0),
            abs(b * b + e * e + h * h - 1.0),
            abs(c * c + f * f + i * i - 1.0),
            abs(a * b + d * e + g * h),
            abs(a * c + d * f + g * i),
            abs(b * c + e * f + h * i),
        )
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        if dev <= tol and det > 0.0:
            return C
    if check:
        with np.errstate(over="ignore", invalid="ignore"):  # huge entries: refused below
            G = np.matmul(np.swapaxes(C, -1, -2), C)
            G -= _I3
            ok = (np.abs(G) <= tol).all() and (det3(C) > 0.0).all()
        if not ok:
            with np.errstate(over="ignore", invalid="ignore"):
                dev, det = rotation_deviation(C)
            bad = (dev > tol) | ~(det > 0.0)
            k = int(np.argmax(bad.reshape(-1)))
            idx = tuple(int(i) for i in np.unravel_index(k, bad.shape))
            where = f" (first at batch index {idx})" if bad.ndim else ""
            raise NotOnManifoldError(
                f"{name} is not a rotation matrix: max |C^T C - I| = "
                f"{dev.reshape(-1)[k]:.3g}, det = {det.reshape(-1)[k]:.6g}{where}; "
                f"tolerance {tol:g} (pass check=False to skip this test)"
            )
    return C


def quat_arg(q, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Validate a (..., 4) quaternion argument; return (q, |q|^2). Zero -> NotOnManifoldError."""
    q = as_array(q, name, (4,))
    if q.ndim == 1:
        w, x, y, z = q.tolist()
        n2 = np.float64(w * w + x * x + y * y + z * z)
    else:
        n2 = np.einsum("...i,...i->...", q, q)
    if not np.all(n2 > QUAT_ZERO**2):
        raise NotOnManifoldError(f"{name} is a zero quaternion (norm below {QUAT_ZERO:g})")
    if not np.all(n2 < QUAT_HUGE**2):
        raise NotOnManifoldError(f"{name} has a norm above {QUAT_HUGE:g} (normalize it first)")
    return q, n2


def check_angle(th, name: str = "rotation vector") -> None:
    """InputError when a rotation angle |φ| (a float or an array of them) exceeds ROTVEC_MAX."""
    if not np.all(th <= ROTVEC_MAX):
        big = float(np.max(th))
        raise InputError(f"{name} has |φ| = {big:.3g} rad, above {ROTVEC_MAX:g} rad: the "
                         "angle is beyond float64 resolution (reduce it modulo 2π)")


def same_batch(*args: tuple[np.ndarray, str, int]) -> None:
    """ShapeError naming the arguments when the batch dimensions of validated arrays (each
    given as (array, name, number of trailing core dims)) do not broadcast."""
    try:
        np.broadcast_shapes(*(a.shape[: a.ndim - k] for a, _, k in args))
    except ValueError:
        desc = ", ".join(f"{n} {a.shape}" for a, n, _ in args)
        raise ShapeError(f"the batch dimensions do not broadcast: {desc}") from None


def finite_result(f, what: str):
    """``f()`` with float warnings silenced; NonFiniteError naming ``what`` when finite
    inputs overflowed into a NaN or ∞ result."""
    with np.errstate(over="ignore", invalid="ignore"):
        res = f()
    if not np.isfinite(res).all():
        raise NonFiniteError(f"{what}: the result overflowed (the inputs are too large for "
                             "float64 arithmetic)")
    return res


def raise_singular(mask: np.ndarray, what: str) -> None:
    """Raise SingularityError if any entry of ``mask`` is set; ``what`` says which singularity."""
    if np.any(mask):
        m = np.asarray(mask)
        where = ""
        if m.ndim:
            k = int(np.argmax(m.reshape(-1)))
            where = f" ({int(m.sum())} of {m.size}; first at batch index "
            where += f"{tuple(int(i) for i in np.unravel_index(k, m.shape))})"
        raise SingularityError(f"{what}{where}")


def safe_div(num: np.ndarray, den: np.ndarray, small: np.ndarray, fallback) -> np.ndarray:
    """num / den where ``small`` is False, ``fallback`` where it is True (no warnings)."""
    return np.where(small, fallback, num / np.where(small, 1.0, den))


# Levi-Civita symbol and the bilinear map M -> adj(M) on row-major 9-vectors:
# cof(M)_ij = ½ ε_iab ε_jcd M_ac M_bd, adj(M) = cof(M)^T.
EPS = np.zeros((3, 3, 3))
EPS[0, 1, 2] = EPS[1, 2, 0] = EPS[2, 0, 1] = 1.0
EPS[0, 2, 1] = EPS[2, 1, 0] = EPS[1, 0, 2] = -1.0
_ADJ_MAP = (0.5 * np.einsum("iab,jcd->acbdji", EPS, EPS)).reshape(81, 9)


def inv3(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse and determinant of (..., 3, 3) matrices through the adjugate (no LAPACK call)."""
    batch = M.shape[:-2]
    m = M.reshape((*batch, 9))
    adj = (m[..., :, None] * m[..., None, :]).reshape((*batch, 81)) @ _ADJ_MAP
    det = np.einsum("...i,...i->...", m[..., :3], adj[..., 0::3])
    small = det == 0.0
    inv = adj / np.where(small, 1.0, det)[..., None]
    return inv.reshape((*batch, 3, 3)), det
