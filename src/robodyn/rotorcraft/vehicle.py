"""Multicopter models: parameters with units, rotor layouts, Newton-Euler dynamics on SO(3).

State ``x = (I_r, ξ_IB, I_v, B_ω, ω_rotor)`` — position and velocity of the CoM in the world
frame I (z up), attitude as a unit quaternion (w, x, y, z), body angular velocity, and the
rotor speeds when the motors have a time constant (``nx = 13 + n`` then, else 13). The tangent
(what ``f`` returns, ``ndx = nx − 1``) is ``(I_ṙ, B_ω, I_v̇, B_ω̇, ω̇_rotor)``; the attitude is
advanced on the group, ``ξ ⊕ δθ = ξ ⊗ exp(δθ)``. The input ``u`` is the commanded rotor
speeds [rad/s], clipped to ``[omega_min, omega_max]``.

Rotor i at ``B_r_i`` with unit axis ``B_n_i`` and spin ``s_i`` (+1: turning counter-clockwise
about n_i) gives the lumped-model force and moment

    F_i = b ω_i² n_i,    M_i = B_r_i × F_i − s_i d ω_i² n_i,

and the mixed-frame Newton-Euler equations (the course's floating-base choice)

    m I_v̇ = C_IB Σ F_i + m I_g,        Θ B_ω̇ + B_ω × Θ B_ω = Σ M_i.

>>> import robodyn as rd
>>> hexa = rd.rotorcraft.hexacopter()
>>> hexa.n_rotors, hexa.nx, hexa.nu
(6, 13, 6)
>>> float(hexa.hover_rotor_speeds()[0])
537.1...
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn.errors import InputError, ShapeError
from robodyn.rotorcraft import _kernels as K

__all__ = [
    "LAYOUTS",
    "Multirotor",
    "MultirotorParams",
    "dynamics",
    "hexacopter",
    "layout_positions",
    "newton_euler_body",
    "newton_euler_inertial",
    "quadrotor",
    "tilted_axes",
]

GRAVITY = 9.81
LAYOUTS = ("+", "x", "hex", "hex+")


def _vec3(v, name: str) -> np.ndarray:
    return as_array(v, name, (3,)).copy()


@dataclass(frozen=True, eq=False)
class MultirotorParams:
    """Physical parameters of a multicopter; SI units, body frame B (z along thrust).

    Attributes:
        mass: m [kg].
        inertia: Θ about the CoM in B, (3, 3) [kg m²].
        rotor_positions: B_r_i, (n, 3) [m], from the CoM.
        rotor_axes: B_n_i, (n, 3) unit thrust directions [-] (e_z unless tilted).
        spins: s_i, (n,) ±1; +1 turns counter-clockwise about n_i, its drag torque is −d ω² n_i.
        thrust_constant: b [N s²] in T = b ω².
        drag_constant: d [N m s²] in Q = d ω².
        motor_time_constant: τ [s] of ω̇ = (ω_cmd − ω)/τ; 0 means ω = ω_cmd.
        omega_min, omega_max: rotor-speed limits [rad/s].
        rotor_radius: R [m] (ground effect, momentum theory).
        rotor_drag: k_rd [N s²/m] of the linear rotor drag H_i = −k_rd ω_i v_hub,⊥.
        frame_drag: c (3,) [N s²/m²] of the body drag D = −c ⊙ |v_a| v_a (body axes).
        ground_effect: scale thrust by 1/(1 − (R/4z)²) (Cheeseman-Bennett) at hub height z.
        efficiency: η_i (n,) [-]: 1 healthy, 0 a failed rotor (no thrust, no torque).
        gravity: g [m/s²], I_g = (0, 0, −g).
        name: a label.
    """

    mass: float
    inertia: np.ndarray
    rotor_positions: np.ndarray
    rotor_axes: np.ndarray
    spins: np.ndarray
    thrust_constant: float
    drag_constant: float
    motor_time_constant: float = 0.0
    omega_min: float = 0.0
    omega_max: float = math.inf
    rotor_radius: float = 0.1
    rotor_drag: float = 0.0
    frame_drag: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ground_effect: bool = False
    efficiency: np.ndarray | None = None
    gravity: float = GRAVITY
    name: str = "multirotor"

    def __post_init__(self) -> None:
        pos = as_array(self.rotor_positions, "rotor_positions", (3,))
        if pos.ndim != 2 or pos.shape[0] < 1:
            raise ShapeError(f"rotor_positions must have shape (n, 3), got {pos.shape}")
        n = pos.shape[0]
        axes = as_array(self.rotor_axes, "rotor_axes", (3,))
        if axes.shape != (n, 3):
            raise ShapeError(f"rotor_axes must have shape ({n}, 3), got {axes.shape}")
        norms = np.linalg.norm(axes, axis=1)
        if np.any(norms < 1e-9):
            raise InputError("rotor_axes must be nonzero vectors")
        spins = as_array(self.spins, "spins")
        if spins.shape != (n,) or not np.all(np.isin(spins, (-1.0, 1.0))):
            raise InputError(f"spins must be {n} values of +1 or -1, got {spins.tolist()}")
        J = as_array(self.inertia, "inertia", (3, 3))
        if J.shape != (3, 3):
            raise ShapeError(f"inertia must have shape (3, 3), got {J.shape}")
        if not np.allclose(J, J.T) or np.linalg.eigvalsh(J).min() <= 0:
            raise InputError("inertia must be symmetric positive definite")
        eff = np.ones(n) if self.efficiency is None else as_array(self.efficiency, "efficiency")
        if eff.shape != (n,) or np.any(eff < 0) or np.any(eff > 1):
            raise InputError(f"efficiency must be {n} values in [0, 1]")
        for name in ("mass", "thrust_constant", "drag_constant", "rotor_radius"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a positive number, got {v!r}")
        for name in ("motor_time_constant", "omega_min", "rotor_drag", "gravity"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise InputError(f"{name} must be a non-negative number, got {v!r}")
        if not self.omega_max > self.omega_min:
            raise InputError(f"omega_max ({self.omega_max}) must exceed omega_min")
        fd = _vec3(self.frame_drag, "frame_drag")
        if np.any(fd < 0):
            raise InputError("frame_drag must be non-negative")
        s = object.__setattr__
        s(self, "rotor_positions", pos.copy())
        s(self, "rotor_axes", axes / norms[:, None])
        s(self, "spins", spins.copy())
        s(self, "inertia", J.copy())
        s(self, "efficiency", eff.copy())
        s(self, "frame_drag", fd)
        for name in ("mass", "thrust_constant", "drag_constant", "motor_time_constant",
                     "omega_min", "omega_max", "rotor_radius", "rotor_drag", "gravity"):
            s(self, name, float(getattr(self, name)))

    @property
    def n_rotors(self) -> int:
        return self.rotor_positions.shape[0]

    def replace(self, **changes: Any) -> MultirotorParams:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


def layout_positions(layout: str | int, arm: float, first_angle: float | None = None) -> np.ndarray:
    """Rotor positions (n, 3) [m] on a circle of radius ``arm`` in the body x-y plane.

    ``"+"``: 0°, 90°, 180°, 270°; ``"x"``: 45° + 90°(i−1); ``"hex"``: 30° + 60°(i−1) (the
    course's hexacopter); ``"hex+"``: 60°(i−1); an integer n: 360°/n apart from
    ``first_angle`` (default 0). Angles run counter-clockwise about the body z axis.

    >>> layout_positions("x", 1.0)[0].round(3)
    array([0.707, 0.707, 0.   ])
    """
    starts = {"+": (4, 0.0), "x": (4, 45.0), "hex": (6, 30.0), "hex+": (6, 0.0)}
    if isinstance(layout, str):
        if layout not in starts:
            raise InputError(f"unknown layout {layout!r}; choose one of: {', '.join(LAYOUTS)}"
                             " or give the number of rotors")
        n, a0 = starts[layout]
        if first_angle is not None:
            a0 = first_angle
    else:
        n, a0 = int(layout), (first_angle or 0.0)
        if n < 1:
            raise InputError(f"the number of rotors must be positive, got {layout}")
    if not arm > 0:
        raise InputError(f"arm must be positive, got {arm}")
    ang = np.deg2rad(a0 + 360.0 / n * np.arange(n))
    return arm * np.stack([np.cos(ang), np.sin(ang), np.zeros(n)], axis=1)


def tilted_axes(positions: ArrayLike, tilts: ArrayLike) -> np.ndarray:
    """Unit rotor axes (n, 3): e_z turned by ``tilts[i]`` [rad] about the arm direction of rotor i.

    Positive tilt turns the axis by the right-hand rule about the (horizontal) arm vector,
    e.g. the alternating ±tilt of fully actuated hexarotors.

    >>> tilted_axes([[1.0, 0, 0]], [0.5]).round(3)
    array([[ 0.   , -0.479,  0.878]])
    """
    p = as_array(positions, "positions", (3,)).reshape(-1, 3)
    t = np.broadcast_to(as_array(tilts, "tilts"), (p.shape[0],))
    arm = p.copy()
    arm[:, 2] = 0.0
    ln = np.linalg.norm(arm, axis=1)
    if np.any(ln < 1e-12):
        raise InputError("a tilted rotor needs a horizontal arm (position off the z axis)")
    a = arm / ln[:, None]
    ez = np.array([0.0, 0.0, 1.0])
    # Rodrigues about a (a ⟂ e_z): cos t e_z + sin t (a × e_z)
    return np.cos(t)[:, None] * ez + np.sin(t)[:, None] * np.cross(a, ez)


def pack(p: MultirotorParams) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The compiled kernels' arrays (geo, sc, J, Jinv) of a parameter set."""
    n = p.n_rotors
    geo = np.zeros((n, K.GEO))
    geo[:, 0:3] = p.rotor_positions
    geo[:, 3:6] = p.rotor_axes
    geo[:, 6] = p.spins
    geo[:, 7] = p.efficiency
    sc = np.zeros(K.NSC)
    sc[K.M], sc[K.G], sc[K.B], sc[K.D] = p.mass, p.gravity, p.thrust_constant, p.drag_constant
    sc[K.TAU], sc[K.WMIN], sc[K.WMAX] = p.motor_time_constant, p.omega_min, p.omega_max
    sc[K.KRD] = p.rotor_drag
    sc[K.CDX : K.CDZ + 1] = p.frame_drag
    sc[K.RADIUS], sc[K.GE] = p.rotor_radius, float(p.ground_effect)
    sc[K.NM] = n if p.motor_time_constant > 0 else 0
    J = np.ascontiguousarray(p.inertia)
    return geo, sc, J, np.linalg.inv(J)


def dynamics(params: MultirotorParams, x: ArrayLike, u: ArrayLike, wind: ArrayLike = (0, 0, 0)
             ) -> np.ndarray:
    """The pure dynamics f(params, x, u) → tangent rate (ndx,), with the wind I_w [m/s].

    >>> import numpy as np
    >>> hexa = hexacopter()
    >>> x = hexa.hover_state()
    >>> bool(np.allclose(dynamics(hexa.params, x, hexa.hover_rotor_speeds()), 0, atol=1e-12))
    True
    """
    geo, sc, J, Jinv = pack(params)
    nx = 13 + int(sc[K.NM])
    x = as_array(x, "x", (nx,))
    u = as_array(u, "u", (params.n_rotors,))
    w = as_array(wind, "wind", (3,))
    n = params.n_rotors
    batch = np.broadcast_shapes(x.shape[:-1], u.shape[:-1], w.shape[:-1])

    def flat(a, k):
        return np.ascontiguousarray(np.broadcast_to(a, (*batch, k)).reshape(-1, k))

    X, U, W = flat(x, nx), flat(u, n), flat(w, 3)
    out = np.empty((X.shape[0], nx - 1))
    K.rates_batch(X, U, W, geo, sc, J, Jinv, out)
    return out.reshape((*batch, nx - 1))


def newton_euler_body(mass: float, inertia: ArrayLike, B_v: ArrayLike, B_omega: ArrayLike,
                      B_F: ArrayLike, B_M: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame Newton-Euler (the exercise's form): returns (B_v̇, B_ω̇).

        m (B_v̇ + B_ω × B_v) = B_F,     Θ B_ω̇ + B_ω × Θ B_ω = B_M

    (B_F includes gravity, C_IBᵀ m I_g.)

    >>> a, al = newton_euler_body(2.0, np.eye(3), [1, 0, 0], [0, 0, 1], [0, 0, 0], [0, 0, 0])
    >>> a.tolist(), al.tolist()
    ([-0.0, -1.0, 0.0], [0.0, 0.0, 0.0])
    """
    J = as_array(inertia, "inertia", (3, 3))
    v, w = as_array(B_v, "B_v", (3,)), as_array(B_omega, "B_omega", (3,))
    F, Mo = as_array(B_F, "B_F", (3,)), as_array(B_M, "B_M", (3,))
    vdot = F / mass - np.cross(w, v)
    wdot = np.linalg.solve(J, (Mo - np.cross(w, w @ J.T))[..., None])[..., 0]
    return vdot, wdot


def newton_euler_inertial(mass: float, inertia: ArrayLike, C_IB: ArrayLike, I_omega: ArrayLike,
                          I_F: ArrayLike, I_M: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Inertial-form Newton-Euler: returns (I_v̇, I_ω̇) with I_Θ = C_IB Θ C_IBᵀ.

        m I_v̇ = I_F,     I_Θ I_ω̇ + I_ω × I_Θ I_ω = I_M

    >>> g = [0, 0, -9.81]
    >>> a, al = newton_euler_inertial(1.0, np.eye(3), np.eye(3), [0, 0, 0], g, [0, 0, 0])
    >>> a.tolist()
    [0.0, 0.0, -9.81]
    """
    J = as_array(inertia, "inertia", (3, 3))
    C = as_array(C_IB, "C_IB", (3, 3))
    w = as_array(I_omega, "I_omega", (3,))
    F, Mo = as_array(I_F, "I_F", (3,)), as_array(I_M, "I_M", (3,))
    IJ = C @ J @ np.swapaxes(C, -1, -2)
    rhs = Mo - np.cross(w, (IJ @ w[..., None])[..., 0])
    return F / mass, np.linalg.solve(IJ, rhs[..., None])[..., 0]


WindField = Callable[[float, np.ndarray], np.ndarray]


class Multirotor:
    """A multicopter as a simulation ``System``: ``f(t, x, u)``, ``integrate``, ``difference``.

    ``wind(t, I_r) -> I_w`` [m/s] (e.g. :mod:`robodyn.rotorcraft.wind`) enters through the
    airspeed, i.e. through the rotor and frame drag.
    """

    # named slices of the state
    R = slice(0, 3)
    XI = slice(3, 7)
    V = slice(7, 10)
    W = slice(10, 13)
    ROTOR = slice(13, None)

    def __init__(self, params: MultirotorParams, wind: WindField | None = None) -> None:
        if not isinstance(params, MultirotorParams):
            raise InputError(f"params must be MultirotorParams, got {type(params).__name__}")
        self.params = params
        self.wind = wind
        self._geo, self._sc, self._J, self._Jinv = pack(params)
        self.n_rotors = params.n_rotors
        self.nm = int(self._sc[K.NM])
        self.nx = 13 + self.nm
        self.ndx = self.nx - 1
        self.nu = self.n_rotors
        self._zero_wind = np.zeros(3)

    def __repr__(self) -> str:
        return f"Multirotor({self.params.name!r}, n_rotors={self.n_rotors}, nx={self.nx})"

    # --- the System protocol --------------------------------------------------------------
    def f(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """ẋ as a tangent vector (ndx,): (I_v, B_ω, I_v̇, B_ω̇, ω̇_rotor)."""
        x = np.asarray(x, dtype=np.float64)
        u = np.asarray(u, dtype=np.float64)
        if x.shape != (self.nx,) or u.shape != (self.nu,):
            raise ShapeError(f"x must have shape ({self.nx},) and u ({self.nu},), "
                             f"got {x.shape} and {u.shape}")
        w = self._zero_wind if self.wind is None else np.asarray(self.wind(t, x[:3]), float)
        out = np.empty(self.ndx)
        K.rates(x, u, w, self._geo, self._sc, self._J, self._Jinv, out)
        return out

    dynamics = f

    def integrate(self, x: np.ndarray, dx: np.ndarray) -> np.ndarray:
        """x ⊕ dx: r + δr, ξ ⊗ exp(δθ), v + δv, ω + δω, ω_rotor + δω_rotor."""
        out = np.empty(self.nx)
        K.oplus(np.asarray(x, float), np.asarray(dx, float), 1.0, out)
        return out

    def difference(self, x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        """x1 ⊖ x0 (ndx,), with the attitude part log(ξ0⁻¹ ⊗ ξ1) in the body frame."""
        from robodyn.spatial import quat_log, quat_multiply

        x0, x1 = np.asarray(x0, float), np.asarray(x1, float)
        dq = quat_multiply(x0[3:7] * [1, -1, -1, -1], x1[3:7])
        dq = dq if dq[0] >= 0 else -dq
        return np.concatenate([x1[:3] - x0[:3], quat_log(dq), x1[7:] - x0[7:]])

    def step(self, x: np.ndarray, u: np.ndarray, dt: float, substeps: int = 1,
             t: float = 0.0) -> np.ndarray:
        """x(t + dt) for a constant u, by ``substeps`` compiled RKMK4 steps (4th order)."""
        x = np.array(x, dtype=np.float64)
        u = np.asarray(u, dtype=np.float64)
        ws = np.empty((K.NWS, self.nx))
        h = dt / substeps
        out = np.empty(self.nx)
        for k in range(substeps):
            w = (self._zero_wind if self.wind is None
                 else np.asarray(self.wind(t + k * h, x[:3]), float))
            K.rkmk4(x, u, w, h, self._geo, self._sc, self._J, self._Jinv, ws, out)
            x, out = out, x
        return x

    # --- physics ---------------------------------------------------------------------------
    def allocation_matrix(self, full: bool = False) -> np.ndarray:
        """A with wrench = A ω²: (4, n) rows (T, M_x, M_y, M_z), or (6, n) (F, M) if ``full``.

        Column i is η_i (b n_i, b r_i × n_i − s_i d n_i); T is the force along body z.
        """
        p = self.params
        F = p.thrust_constant * p.rotor_axes
        Mo = np.cross(p.rotor_positions, F) - (p.spins * p.drag_constant)[:, None] * p.rotor_axes
        A = (np.concatenate([F, Mo], axis=1) * p.efficiency[:, None]).T
        return A if full else A[2:]

    def wrench(self, omega: ArrayLike) -> np.ndarray:
        """Body wrench (F (3), M (3)) of the rotor speeds ω (lumped model, no aerodynamics)."""
        w = as_array(omega, "omega", (self.n_rotors,))
        return (self.allocation_matrix(full=True) @ (w**2)[..., None])[..., 0]

    def hover_rotor_speeds(self) -> np.ndarray:
        """Rotor speeds [rad/s] whose wrench is (0, 0, m g, 0, 0, 0): min-norm ω² = A⁺ w.

        For n identical upright rotors placed symmetrically this is √(m g / (n b)).
        Raises InputError when the vehicle cannot hover (a rotor would need ω² < 0 or
        more than omega_max, or the wrench is not reachable).
        """
        p = self.params
        A = self.allocation_matrix(full=True)
        target = np.array([0, 0, p.mass * p.gravity, 0, 0, 0])
        w2 = np.linalg.lstsq(A, target, rcond=None)[0]
        scale = p.mass * p.gravity
        if np.abs(A @ w2 - target).max() > 1e-9 * scale:
            raise InputError(f"{p.name} cannot produce the hover wrench with its rotors")
        tol = 1e-9 * np.abs(w2).max()
        if w2.min() < -tol or np.sqrt(max(w2.max(), 0)) > p.omega_max:
            raise InputError(f"{p.name} cannot hover within 0 <= ω <= omega_max "
                             f"(needs ω² = {np.round(w2, 3).tolist()})")
        return np.sqrt(np.clip(w2, 0, None))

    def hover_state(self, position: ArrayLike = (0, 0, 0), yaw: float = 0.0) -> np.ndarray:
        """The hover equilibrium: at ``position`` [m] with ``yaw`` [rad], at rest."""
        x = np.zeros(self.nx)
        x[:3] = _vec3(position, "position")
        x[3], x[6] = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
        if self.nm:
            x[13:] = self.hover_rotor_speeds()
        return x

    def state(self, position: ArrayLike = (0, 0, 0), attitude: ArrayLike = (1, 0, 0, 0),
              velocity: ArrayLike = (0, 0, 0), omega: ArrayLike = (0, 0, 0),
              rotor_speeds: ArrayLike | None = None) -> np.ndarray:
        """Assemble a state; the quaternion ``attitude`` (w, x, y, z) is normalized."""
        q = as_array(attitude, "attitude", (4,))
        nq = np.linalg.norm(q)
        if q.shape != (4,) or nq < 1e-12:
            raise InputError("attitude must be a nonzero quaternion (w, x, y, z)")
        x = np.concatenate([_vec3(position, "position"), q / nq, _vec3(velocity, "velocity"),
                            _vec3(omega, "omega")])
        if self.nm:
            rs = self.hover_rotor_speeds() if rotor_speeds is None else as_array(
                rotor_speeds, "rotor_speeds", (self.n_rotors,))
            x = np.concatenate([x, rs])
        return x

    def with_failed_rotors(self, *indices: int) -> Multirotor:
        """The same vehicle with rotors ``indices`` (0-based) producing nothing (η_i = 0)."""
        eff = self.params.efficiency.copy()
        for i in indices:
            if not 0 <= i < self.n_rotors:
                raise InputError(f"rotor index {i} out of range 0..{self.n_rotors - 1}")
            eff[i] = 0.0
        return Multirotor(self.params.replace(efficiency=eff), wind=self.wind)

    def with_params(self, **changes: Any) -> Multirotor:
        """The same vehicle with some parameters changed."""
        return Multirotor(self.params.replace(**changes), wind=self.wind)

    def with_wind(self, wind: WindField | None) -> Multirotor:
        return Multirotor(self.params, wind=wind)


def _alternating(n: int, first: int = 1) -> np.ndarray:
    return first * (-1.0) ** np.arange(n)


def hexacopter(**overrides: Any) -> Multirotor:
    """The course's hexacopter (exercise 4): arm 0.215 m, b = 8.5e-6 N s², d = 8.04e-5 N m s²,
    Θ = diag(0.034, 0.034, 0.09) kg m², m = 1.5 kg, rotor i at 30° + 60°(i−1), alternating
    spins (rotor 1 counter-clockwise), instantaneous motors, ω ≥ 0 only (no upper limit).

    Any :class:`MultirotorParams` field can be overridden.

    >>> hexacopter(mass=2.0).params.mass
    2.0
    """
    kw = dict(
        mass=1.5,
        inertia=np.diag([0.034, 0.034, 0.09]),
        rotor_positions=layout_positions("hex", 0.215),
        rotor_axes=np.tile([0.0, 0.0, 1.0], (6, 1)),
        spins=_alternating(6),
        thrust_constant=8.5e-6,
        drag_constant=8.04e-5,
        rotor_radius=0.127,
        name="hexacopter",
    )
    kw.update(overrides)
    return Multirotor(MultirotorParams(**kw))


def quadrotor(mass: float = 0.03, arm: float = 0.043, layout: str = "x",
              inertia: ArrayLike | Sequence[float] = (1.43e-5, 1.43e-5, 2.89e-5),
              thrust_constant: float = 2.3e-8, drag_constant: float = 7.8e-10,
              motor_time_constant: float = 0.0, omega_max: float = 2500.0,
              spins: ArrayLike | None = None, **overrides: Any) -> Multirotor:
    """A quadrotor; the defaults are Crazyflie-sized (30 g, 43 mm arms, Forster 2015's
    identified b = 2.3e-8 N s², d = 7.8e-10 N m s², ω ≤ 2500 rad/s).

    ``layout`` is ``"x"`` or ``"+"`` (rotor 1 at 45° or 0°, counter-clockwise numbering,
    spins +, −, +, −); ``inertia`` is a diagonal (3,) or a (3, 3) matrix [kg m²]. Other
    :class:`MultirotorParams` fields pass through ``overrides`` (e.g. rotor_positions).

    >>> q = quadrotor()
    >>> round(float(q.hover_rotor_speeds()[0]), 1)
    1788.6
    """
    if layout not in ("x", "+"):
        raise InputError(f"unknown quadrotor layout {layout!r}; choose one of: x, +")
    J = np.asarray(inertia, dtype=float)
    J = np.diag(J) if J.shape == (3,) else J
    pos = overrides.pop("rotor_positions", layout_positions(layout, arm))
    n = np.asarray(pos).shape[0]
    kw = dict(
        mass=mass,
        inertia=J,
        rotor_positions=pos,
        rotor_axes=overrides.pop("rotor_axes", np.tile([0.0, 0.0, 1.0], (n, 1))),
        spins=_alternating(n) if spins is None else spins,
        thrust_constant=thrust_constant,
        drag_constant=drag_constant,
        motor_time_constant=motor_time_constant,
        omega_max=omega_max,
        rotor_radius=overrides.pop("rotor_radius", 0.023),
        name=overrides.pop("name", "quadrotor"),
    )
    kw.update(overrides)
    return Multirotor(MultirotorParams(**kw))
