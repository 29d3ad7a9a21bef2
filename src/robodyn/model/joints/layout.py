"""The named model layout every joint-agnostic kernel reads (one place, no literal offsets).

A model is packed once into two 2-D arrays with one row per body (topological order,
a parent before its children), row 0 being the world (MuJoCo's body 0: parent of every
root, at rest, accelerating with -g so that gravity enters as a base acceleration);
kernels index them with the column constants below, which numba freezes at compile time:

- ``mi`` (nb + 1, NI) int64: ``I_KIND`` (a ``K_*`` joint kind), ``I_PARENT`` (the
  parent's row, 0 for roots, -1 for the world row), ``I_IQ``/``I_IV`` (first q / v index),
  ``I_NQ``/``I_NV``, and ``I_MIMIC`` (the driving row of a mimic joint, -1 if none;
  reserved for mimic joints: q_j = a q_i + b with ``F_MIMIC_A``/``F_MIMIC_B``, nv = 0).
- ``mf`` (nb + 1, NF) float64: the placement E = C_λJ (row-major) and t = λ_r_λJ of the
  joint frame in the parent at q = 0, the joint parameters (``F_AX1``, ``F_AX2`` unit
  axes in the joint frame, ``F_PITCH`` [m/rad]), the body inertia about its origin
  (m, h = m B_r_BS, Θ_O = Θ_S + m [c]×ᵀ[c]× as xx, yy, zz, xy, xz, yz) and the per-dof
  armature and viscous damping (``F_ARM``, ``F_DAMP``, up to ``MAX_NV`` dofs), and what
  the joint precomputes from them (``F_K1``, ``F_K2``, ``F_EA``). The world row holds
  gravity at ``F_GRAVITY``.

A workspace ``ws`` (nb + 1, NW) float64, one row per body, holds what a kernel computes per
state, in the columns from ``W0`` = NF on; the columns before are the model's, so one
array ``d`` = [mf | workspace] serves as both (the single-state kernels take it so, one
argument fewer to unbox per call). Per state: the joint transform X_λi as (C = C_λi,
p = λ_r_λi) at ``W_C``/``W_P``, the motion subspace S_i (up to 6 columns of 6, (linear,
angular), body coordinates) at ``W_S``, the velocity-product bias c_J at ``W_CJ``,
twists, accelerations, forces, world poses and the ABA / CRBA quantities. Spatial
vectors are (linear, angular) in body coordinates.
"""

from __future__ import annotations

import numpy as np

# -- joint kinds (the first four equal robodyn.model.JointType's values) ---------------------
K_FIXED = 0
K_REVOLUTE = 1  # about F_AX1 (continuous = revolute without limits)
K_PRISMATIC = 2  # along F_AX1
K_FREE = 3  # q = (I_r_IB, ξ_IB (w, x, y, z)), u = (I_v_B, B_ω_IB)
K_SPHERICAL = 4  # q = ξ (w, x, y, z), u = B_ω (child-frame angular velocity)
K_PLANAR = 5  # q = (x, y, θ) in the joint frame's xy-plane, u = q̇
K_TRANSLATION = 6  # q = J_r (3), u = q̇
K_UNIVERSAL = 7  # C_J = Rot(F_AX1, q0) Rot(F_AX2, q1)
K_HELICAL = 8  # Rot(F_AX1, θ) and translation F_PITCH θ along F_AX1
N_KINDS = 9

KIND_NAMES = ("fixed", "revolute", "prismatic", "free", "spherical", "planar", "translation",
              "universal", "helical")
#: names that parse to each kind (URDF, MJCF and Pinocchio spellings)
KIND_ALIASES = {"fixed": K_FIXED, "revolute": K_REVOLUTE, "continuous": K_REVOLUTE,
                "hinge": K_REVOLUTE, "prismatic": K_PRISMATIC, "slide": K_PRISMATIC,
                "free": K_FREE, "floating": K_FREE, "freeflyer": K_FREE,
                "spherical": K_SPHERICAL, "ball": K_SPHERICAL, "planar": K_PLANAR,
                "translation": K_TRANSLATION, "universal": K_UNIVERSAL, "helical": K_HELICAL}
#: (nq, nv) of each kind
KIND_NQ = (0, 1, 1, 7, 4, 3, 3, 2, 1)
KIND_NV = (0, 1, 1, 6, 3, 3, 3, 2, 1)
MAX_NV = 6

# -- mi columns --------------------------------------------------------------------------------
I_KIND, I_PARENT, I_IQ, I_IV, I_NQ, I_NV, I_MIMIC = range(7)
NI = 7

# -- mf columns --------------------------------------------------------------------------------
F_E = 0  # 9: C_λJ row-major
F_T = 9  # 3: λ_r_λJ
F_AX1 = 12  # 3
F_AX2 = 15  # 3
F_PITCH = 18
F_MASS = 19
F_H = 20  # 3: h = m c
F_THO = 23  # 6: Θ_O xx, yy, zz, xy, xz, yz
F_ARM = 29  # MAX_NV
F_DAMP = F_ARM + MAX_NV  # MAX_NV
F_MIMIC_A = F_DAMP + MAX_NV
F_MIMIC_B = F_MIMIC_A + 1
F_K1 = F_MIMIC_B + 1  # 9: E [a]× (revolute, helical: C_λi = E + sin θ K1 + (1 − cos θ) K2)
F_K2 = F_K1 + 9  # 9: E [a]×²
F_EA = F_K2 + 9  # 3: E a
F_GRAVITY = F_AX1  # 3, world row only
NF = F_EA + 3

# -- ws columns (per body) ---------------------------------------------------------------------
W0 = NF  # the workspace columns follow the model's: one array can hold both
W_C = W0 + 0  # 9: C_λi row-major
W_P = W0 + 9  # 3: λ_r_λi
W_V = W0 + 12  # 6: twist v_i
W_A = W0 + 18  # 6: acceleration a_i
W_F = W0 + 24  # 6: force f_i
W_CJ = W0 + 30  # 6: c_J
W_S = W0 + 36  # 36: S columns, dof k at W_S + 6 k
W_RW = W0 + 72  # 9: C_Ii
W_PW = W0 + 81  # 3: I_r_Ii
W_IA = W0 + 84  # 36: articulated (ABA) or composite (CRBA) inertia, 6 × 6 row-major
W_PA = W0 + 120  # 6: bias force p_A
W_U = W0 + 126  # 36: U = I_A S, dof k at W_U + 6 k
W_DI = W0 + 162  # 36: D⁻¹ (nv × nv, row-major with stride MAX_NV)
W_UU = W0 + 198  # 6: u = τ − Sᵀ p_A
W_VJ = W0 + 204  # 6: S q̇
W_TMP = W0 + 210  # 36: scratch
W_TMP2 = W0 + 246  # 9: scratch
W_NEXT = W0 + 255  # a chain's rows, root first: row 0 holds n, row k the k-th (k = 1 … n)
NW = W0 + 256  # the row width of a workspace

# -- the model array d: what the single-state kernels take (3 arrays for a frame pose) -------
D_I = NW  # NI columns: the row's mi record as floats (exact), read as int(d[i, D_I + I_*])
D_NR = D_I + NI  # row 0 only: the number of body rows nb + 1
ND = D_NR + 1  # the row width of d; one row per frame follows the body rows
FS_ROW, FS_C, FS_R = 0, 1, 10  # a frame row: body row, C_BF (9, row-major), B_r_BF (3)

# -- status codes ------------------------------------------------------------------------------
OK, BAD_KIND, BAD_QUAT, NOT_PD = 0, 1, 2, 3


def model_array(mi: np.ndarray, mf: np.ndarray, specs=()) -> tuple[np.ndarray, list[int]]:
    """(d, rows): the one array the single-state kernels take, (nb + 1 + nf, ND) float64:
    per body row [mf | workspace | mi as floats], the number of body rows at row 0's
    ``D_NR``, then one row per frame spec (its first 13 fields: ``FS_ROW``, ``FS_C``,
    ``FS_R``; the kernels walk the chain through the parents). ``rows``: each frame's row.
    Integers travel as floats (exact), so one array argument carries model, workspace and
    frames without views (each array argument, and each view, costs time per call)."""
    nr = mi.shape[0]
    d = np.zeros((nr + len(specs), ND))
    d[:nr, :NF] = mf
    d[0, W_RW] = d[0, W_RW + 4] = d[0, W_RW + 8] = 1.0
    d[:nr, D_I:D_I + NI] = mi
    d[0, D_NR] = nr
    for k, s in enumerate(specs):
        d[nr + k, :13] = s[:13]
    return d, [nr + k for k in range(len(specs))]


def workspace(nrows: int, mf: np.ndarray | None = None) -> np.ndarray:
    """A fresh per-state workspace (nrows = nb + 1, NW), the world row at rest; with ``mf``
    its model columns [0, NF) hold mf: the one model-and-workspace array ``d`` that the
    single-state kernels take (one argument fewer to unbox per call)."""
    ws = np.zeros((nrows, NW))
    if mf is not None:
        ws[:, :NF] = mf
    ws[0, W_RW] = ws[0, W_RW + 4] = ws[0, W_RW + 8] = 1.0
    return ws
