"""sin and cos without a libm call, for compiled kernels of every layer.

The argument reduction and minimax polynomials of FreeBSD's msun (e_rem_pio2.c with its
second iteration, k_sin.c, k_cos.c), written without branches so that loops over
configurations vectorize (libm's sin and cos cannot: ≈ 20 ns a pair against ≈ 2 ns in
SIMD lanes). Error ≤ 1 ulp of the result's magnitude 1 (|error| ≤ 1.2e-16) for
|x| ≤ SC_BIG; ``sincos1`` uses libm's beyond it and for NaN.

The same arithmetic as ``robodyn.kinematics._core._sincos`` (whose kernels should import
it from here: the joint module, in the model layer, may not import kinematics).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# scalar in, scalars out: a plain call (no arrays to reference-count), LLVM inlines it
_OPTS = {"cache": True, "fastmath": False, "error_model": "numpy"}

SC_BIG = 1.0e5
_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00  # first 33 bits of pi/2
_PIO2_2 = 6.07710050630396597660e-11  # second 33 bits
_PIO2_2T = 2.02226624879595063154e-21  # pi/2 - (_PIO2_1 + _PIO2_2)
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, \
    -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, \
    1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, \
    2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, \
    -1.13596475577881948265e-11


@njit(**_OPTS)
def sincos(x):
    """(sin x, cos x) for |x| ≤ SC_BIG, branch-free: x = n π/2 + y, |y| ≤ π/4."""
    fn = np.rint(x * _INVPIO2)
    r = x - fn * _PIO2_1  # exact (fn < 2^20, _PIO2_1 has 33 bits)
    w = fn * _PIO2_2
    t = r
    r = t - w
    w = fn * _PIO2_2T - ((t - r) - w)
    y = r - w
    n = np.int64(fn)
    z = y * y
    v = z * z
    rs = _S2 + z * (_S3 + z * _S4) + z * v * (_S5 + z * _S6)
    sn = y + z * y * (_S1 + z * rs)
    rc = z * (_C1 + z * (_C2 + z * _C3)) + v * v * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    u = 1.0 - hz
    cs = u + (((1.0 - u) - hz) + z * rc)
    odd = (n & 1) != 0
    s = cs if odd else sn
    c = sn if odd else cs
    s = -s if (n & 2) != 0 else s
    c = -c if ((n + 1) & 2) != 0 else c
    return (x if x == 0.0 else s), c  # sin(-0) = -0


@njit(**_OPTS)
def sincos1(x):
    """(sin x, cos x): ``sincos``, or libm's for |x| > SC_BIG and NaN (as the batches do)."""
    if abs(x) <= SC_BIG:
        return sincos(x)
    return np.sin(x), np.cos(x)
