"""A robot model as a simulated system: x = (q, v), ẋ = (v, u̇) with u̇ from ABA or the KKT.

    M(q) u̇ + b + g = τ(u) − D v + τ_friction + Σ J_iᵀ F_ext,i + τ_contacts

- τ(u) = Sᵀ clip(u, ±τ_max): the inputs are the actuated joints' torques
  (all joints of a fixed base; all but the free joint of a floating base; or
  the joints named in ``actuated``), clipped at ``torque_limit`` (default: the
  model's effort limits);
- D v: the model's viscous joint damping (``damping=False`` drops it);
- τ_friction = −τ_c tanh(v / v_ε): regularized Coulomb joint friction;
- F_ext,i: ``external_wrench(t, q, v)`` (or a constant (nb, 6) array), world
  wrenches at body origins, as in :func:`robodyn.aba`;
- τ_contacts: soft contacts (:class:`~robodyn.sim.contacts.SoftContact`) or,
  with ``hard_contacts``, the constraint-consistent dynamics.

The state lives on the model's manifold: for a floating base,
x ⊕ dx = (r + Δr, ξ ⊗ exp(Δθ), q_j + Δq_j, v + Δv), a compiled kernel.

>>> import numpy as np
>>> import robodyn as rd
>>> sys = RobotSystem(rd.models.pendulum())
>>> sys.nx, sys.ndx, sys.nu
(2, 2, 1)
>>> sys.f(0.0, np.array([0.5, 0.0]), np.zeros(1)).round(4)    # θ̈ = −g/l sin θ
array([ 0.    , -4.7032])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numba import njit

from robodyn._typing import ArrayLike
from robodyn.dynamics.articulated_body import aba
from robodyn.dynamics.composite_rigid_body import mass_matrix
from robodyn.dynamics.constrained import constrained_forward_dynamics, impact_map
from robodyn.errors import InputError, ShapeError
from robodyn.kinematics.forward import forward_kinematics
from robodyn.model.joint import JointType
from robodyn.model.model import Model
from robodyn.sim.contacts import HardContacts, SoftContact

__all__ = ["RobotSystem"]


@njit(cache=True)
def _plus_kernel(X, D, nq, sq, sv, fq, fv, OUT):
    """OUT = X ⊕ D for rows of X (B, nq + nv), D (B, 2 nv): scalar joints add, free joints
    (position + quaternion at fq, velocity at fv) compose ξ ⊗ exp(Δθ)."""
    nv = D.shape[1] // 2
    for b in range(X.shape[0]):
        for k in range(sq.shape[0]):
            OUT[b, sq[k]] = X[b, sq[k]] + D[b, sv[k]]
        for k in range(fq.shape[0]):
            iq, iv = fq[k], fv[k]
            for j in range(3):
                OUT[b, iq + j] = X[b, iq + j] + D[b, iv + j]
            t0, t1, t2 = D[b, iv + 3], D[b, iv + 4], D[b, iv + 5]
            a = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            if a < 1e-8:
                c, s = 1.0 - a * a / 8.0, 0.5 - a * a / 48.0
            else:
                c, s = np.cos(0.5 * a), np.sin(0.5 * a) / a
            dw, dx, dy, dz = c, s * t0, s * t1, s * t2
            w, x, y, z = X[b, iq + 3], X[b, iq + 4], X[b, iq + 5], X[b, iq + 6]
            rw = w * dw - x * dx - y * dy - z * dz
            rx = w * dx + x * dw + y * dz - z * dy
            ry = w * dy - x * dz + y * dw + z * dx
            rz = w * dz + x * dy - y * dx + z * dw
            n = 1.0 / np.sqrt(rw * rw + rx * rx + ry * ry + rz * rz)
            OUT[b, iq + 3], OUT[b, iq + 4] = rw * n, rx * n
            OUT[b, iq + 5], OUT[b, iq + 6] = ry * n, rz * n
        for j in range(nv):
            OUT[b, nq + j] = X[b, nq + j] + D[b, nv + j]


@njit(cache=True)
def _minus_kernel(X0, X1, nq, sq, sv, fq, fv, OUT):
    """OUT = X1 ⊖ X0 (rows): joint differences, Δr and log(ξ0⁻¹ ⊗ ξ1), Δv."""
    nv = OUT.shape[1] // 2
    for b in range(X0.shape[0]):
        for k in range(sq.shape[0]):
            OUT[b, sv[k]] = X1[b, sq[k]] - X0[b, sq[k]]
        for k in range(fq.shape[0]):
            iq, iv = fq[k], fv[k]
            for j in range(3):
                OUT[b, iv + j] = X1[b, iq + j] - X0[b, iq + j]
            w, x, y, z = X0[b, iq + 3], -X0[b, iq + 4], -X0[b, iq + 5], -X0[b, iq + 6]
            w1, x1, y1, z1 = X1[b, iq + 3], X1[b, iq + 4], X1[b, iq + 5], X1[b, iq + 6]
            rw = w * w1 - x * x1 - y * y1 - z * z1
            rx = w * x1 + x * w1 + y * z1 - z * y1
            ry = w * y1 - x * z1 + y * w1 + z * x1
            rz = w * z1 + x * y1 - y * x1 + z * w1
            if rw < 0.0:
                rw, rx, ry, rz = -rw, -rx, -ry, -rz
            sn = np.sqrt(rx * rx + ry * ry + rz * rz)
            ang = 2.0 * np.arctan2(sn, rw)
            f = 2.0 / rw if sn < 1e-12 else ang / sn
            OUT[b, iv + 3], OUT[b, iv + 4], OUT[b, iv + 5] = f * rx, f * ry, f * rz
        for j in range(nv):
            OUT[b, nv + j] = X1[b, nq + j] - X0[b, nq + j]


class RobotSystem:
    """A :class:`~robodyn.model.Model` as a :class:`~robodyn.sim.system.System` (see module).

    ``actuated``: joint names whose torques are the inputs (default: every
    joint but a free one); ``torque_limit``: None (the model's effort limits),
    False (none), or a scalar / (nu,) array; ``coulomb``: joint Coulomb
    friction torque(s) [N m] (scalar or (nv,)), smoothed over
    ``friction_velocity`` [rad/s]; ``contacts``: soft contacts;
    ``hard_contacts``: a :class:`~robodyn.sim.contacts.HardContacts`.
    Without hard contacts the system is ``batched`` (states (B, nx)).
    """

    def __init__(self, model: Model, *, actuated: Sequence[str] | None = None,
                 torque_limit: bool | ArrayLike | None = None, damping: bool = True,
                 coulomb: ArrayLike = 0.0,
                 friction_velocity: float = 1e-2,
                 external_wrench: Callable | np.ndarray | None = None,
                 contacts: Sequence[SoftContact] = (),
                 hard_contacts: HardContacts | None = None) -> None:
        self.model = model
        nq, nv = model.nq, model.nv
        self.nq, self.nv = nq, nv
        self.nx, self.ndx, self.split = nq + nv, 2 * nv, nv
        if actuated is None:
            idx = [model.idx_v[i] + k for i, b in enumerate(model.bodies)
                   if b.joint.type != JointType.FREE for k in range(b.joint.nv)]
        else:
            if isinstance(actuated, str):
                actuated = [actuated]
            idx = []
            for name in actuated:
                s = model.v_slice(name)
                if model.joint(name).type == JointType.FREE:
                    raise InputError(f"{name!r} is the free joint; it cannot be actuated")
                idx.extend(range(s.start, s.stop))
        self.actuated = np.asarray(idx, dtype=np.int64)
        self.nu = len(idx)
        self._all = self.nu == nv and np.array_equal(self.actuated, np.arange(nv))
        if torque_limit is False:
            lim = np.full(self.nu, np.inf)
        elif torque_limit is None:
            lim = np.asarray(model.effort_limit, dtype=float)[self.actuated] if nv else \
                np.zeros(0)
            lim = np.where(lim > 0, lim, np.inf)
        else:
            lim = np.broadcast_to(np.asarray(torque_limit, dtype=float), (self.nu,)).copy()
            if (lim <= 0).any():
                raise InputError(f"torque_limit must be positive, got {torque_limit!r}")
        self.torque_limit = lim
        self._clip = bool(np.isfinite(lim).any())
        self.damping = bool(damping)
        self.coulomb = np.broadcast_to(np.asarray(coulomb, dtype=float), (nv,)).copy()
        if (self.coulomb < 0).any():
            raise InputError(f"coulomb friction must be non-negative, got {coulomb!r}")
        self._coulomb = bool(self.coulomb.any())
        self.friction_velocity = float(friction_velocity)
        if external_wrench is not None and not callable(external_wrench):
            w = np.asarray(external_wrench, dtype=float)
            if w.shape != (model.nbodies, 6):
                raise ShapeError(f"external_wrench must have shape ({model.nbodies}, 6), "
                                 f"got {w.shape}")
            self._fext_const: np.ndarray | None = w
            self._fext_fun = None
        else:
            self._fext_const, self._fext_fun = None, external_wrench
        self.contacts = tuple(contacts)
        for c in self.contacts:
            if not isinstance(c, SoftContact):
                raise InputError("contacts must be SoftContact instances (pass hard contacts "
                                 "as hard_contacts=HardContacts(...))")
        self.hard = hard_contacts
        self.batched = hard_contacts is None
        self.signals: dict = {}
        # manifold bookkeeping
        sq, sv, fq, fv = [], [], [], []
        for i, b in enumerate(model.bodies):
            if b.joint.type == JointType.FREE:
                fq.append(model.idx_q[i])
                fv.append(model.idx_v[i])
            elif b.joint.nq == 1:
                sq.append(model.idx_q[i])
                sv.append(model.idx_v[i])
        self._sq, self._sv = np.array(sq, dtype=np.int64), np.array(sv, dtype=np.int64)
        self._fq, self._fv = np.array(fq, dtype=np.int64), np.array(fv, dtype=np.int64)
        if fq:  # a manifold state: give integrate / difference (vector spaces go without)
            self.integrate = self._integrate
            self.difference = self._difference

    def __repr__(self) -> str:
        extra = f", {len(self.contacts)} soft contacts" if self.contacts else ""
        if self.hard is not None:
            extra += f", hard contacts {list(self.hard.frames)}"
        return f"<RobotSystem {self.model.name!r}: nx={self.nx}, nu={self.nu}{extra}>"

    # -- manifold ------------------------------------------------------------
    def _integrate(self, x, dx):
        """x ⊕ dx on (configuration manifold) × ℝ^nv."""
        x = np.asarray(x, dtype=float)
        dx = np.asarray(dx, dtype=float)
        shape = np.broadcast_shapes(x.shape[:-1], dx.shape[:-1])
        X = np.ascontiguousarray(np.broadcast_to(x, (*shape, self.nx))).reshape(-1, self.nx)
        D = np.ascontiguousarray(np.broadcast_to(dx, (*shape, self.ndx))).reshape(-1, self.ndx)
        out = np.empty_like(X)
        _plus_kernel(X, D, self.nq, self._sq, self._sv, self._fq, self._fv, out)
        return out.reshape(*shape, self.nx)

    def _difference(self, x0, x1):
        """x1 ⊖ x0 (tangent, ndx)."""
        x0 = np.asarray(x0, dtype=float)
        x1 = np.asarray(x1, dtype=float)
        shape = np.broadcast_shapes(x0.shape[:-1], x1.shape[:-1])
        A = np.ascontiguousarray(np.broadcast_to(x0, (*shape, self.nx))).reshape(-1, self.nx)
        B = np.ascontiguousarray(np.broadcast_to(x1, (*shape, self.nx))).reshape(-1, self.nx)
        out = np.empty((A.shape[0], self.ndx))
        _minus_kernel(A, B, self.nq, self._sq, self._sv, self._fq, self._fv, out)
        return out.reshape(*shape, self.ndx)

    def state(self, q: ArrayLike, v: ArrayLike | None = None) -> np.ndarray:
        """x = (q, v) (v = 0 by default).

        >>> import robodyn as rd
        >>> RobotSystem(rd.models.pendulum()).state([0.1])
        array([0.1, 0. ])
        """
        q = np.asarray(q, dtype=float)
        v = np.zeros((*q.shape[:-1], self.nv)) if v is None else np.asarray(v, dtype=float)
        return np.concatenate([q, v], axis=-1)

    def configuration_rate(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx[:nv] = v (u = v: the tangent of q is the generalized velocity)."""
        return x[..., self.nq :].copy()

    # -- forces -----------------------------------------------------------------
    def joint_torques(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """τ (..., nv) = Sᵀ clip(u) + τ_friction + τ_contacts (soft), without damping."""
        q, v = x[..., : self.nq], x[..., self.nq :]
        u = np.asarray(u, dtype=float)
        if self._clip:
            u = np.clip(u, -self.torque_limit, self.torque_limit)
        if self._all:
            tau = np.array(np.broadcast_to(u, v.shape), dtype=float)
        else:
            tau = np.zeros(v.shape)
            tau[..., self.actuated] = u
        if self._coulomb:
            tau -= self.coulomb * np.tanh(v / self.friction_velocity)
        for c in self.contacts:
            tau += c.generalized_force(self.model, q, v)
        return tau

    def input_signals(self, u: ArrayLike) -> dict:
        """{"tau_applied": clip(u, ±τ_max)} (..., nu): the torques the actuators apply for the
        command u (the simulation logs it next to ``u``, the command)."""
        u = np.asarray(u, dtype=float)
        return {"tau_applied": np.clip(u, -self.torque_limit, self.torque_limit)
                if self._clip else u.copy()}

    def implicit_acceleration(self, t: float, x: np.ndarray, u: np.ndarray, h: float,
                              velocity_gain: ArrayLike | None = None) -> np.ndarray:
        """u̇ (..., nv) of (M + h K) u̇ = M f_u̇(t, x, u), K = Sᵀ K_v S + D + ∂τ_friction/∂v.

        The velocity-dependent forces taken at v + h u̇ (``integrator="implicitfast"``):
        ``velocity_gain`` K_v = −∂u/∂v, (nu,) or (nu, nu), of the controller (rows of
        inputs at their torque limit drop out: their torque does not change), the joint
        damping D (when ``damping``) and the slope of the smoothed Coulomb friction.
        """
        if self.hard is not None:
            raise InputError("integrator 'implicitfast' does not take hard contacts (the KKT "
                             "system): use 'rk4' or 'semi-implicit'")
        nv, nq = self.nv, self.nq
        x = np.asarray(x, dtype=float)
        a0 = self.f(t, x, u)[..., nv:]
        batch = x.shape[:-1]
        K = np.zeros((*batch, nv, nv))
        dg = np.zeros((*batch, nv))
        if self.damping:
            dg = dg + np.asarray(self.model.damping, dtype=float)
        if self._coulomb:
            th = np.tanh(x[..., nq:] / self.friction_velocity)
            dg = dg + self.coulomb / self.friction_velocity * (1.0 - th * th)
        idx = np.arange(nv)
        K[..., idx, idx] = dg
        if velocity_gain is not None and self.nu:
            G = np.asarray(velocity_gain, dtype=float)
            G = np.diag(np.broadcast_to(G, (self.nu,))) if G.ndim <= 1 else G
            G = np.broadcast_to(G, (*batch, self.nu, self.nu))
            if self._clip:
                sat = np.abs(np.asarray(u, dtype=float)) >= self.torque_limit
                G = np.where(np.broadcast_to(sat, (*batch, self.nu))[..., :, None], 0.0, G)
            a = self.actuated
            K[..., a[:, None], a[None, :]] += G
        if not K.any():
            return a0
        M = mass_matrix(self.model, x[..., :nq])
        return np.linalg.solve(M + h * K, (M @ a0[..., None]))[..., 0]

    def _fext(self, t, q, v):
        if self._fext_fun is not None:
            return self._fext_fun(t, q, v)
        return self._fext_const

    # -- dynamics -----------------------------------------------------------------
    def f(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """ẋ = (v, u̇) (tangent, 2 nv)."""
        nq = self.nq
        q, v = x[..., :nq], x[..., nq:]
        tau = self.joint_torques(t, x, u)
        fext = self._fext(t, q, v)
        if self.hard is not None:
            self._init_modes(x)
            h = self.hard
            if h.active.any():
                frames = [fr for fr, a in zip(h.frames, h.active) if a]
                a, _ = constrained_forward_dynamics(self.model, q, v, tau, frames, h.baumgarte,
                                                    anchors=h.anchors[h.active], axes=h.axes,
                                                    f_ext=fext, passive=self.damping)
            else:
                a = aba(self.model, q, v, tau, fext, passive=self.damping)
        else:
            a = aba(self.model, q, v, tau, fext, passive=self.damping)
        out = np.empty((*x.shape[:-1], self.ndx))
        out[..., : self.nv] = v
        out[..., self.nv :] = a
        return out

    # -- hard contacts: modes -----------------------------------------------------------
    def reset(self) -> None:
        """Forget contact modes (called by :func:`~robodyn.sim.simulate` before a run)."""
        if self.hard is not None:
            self.hard.reset()
        self.signals = {}

    def _gaps(self, q, v):
        h = self.hard
        kin = forward_kinematics(self.model, q)
        r = np.array([kin.frame_pose(fr)[:3, 3] for fr in h.frames])
        rd = np.array([kin.frame_jacobian(fr)[:3] @ v for fr in h.frames])
        n = h.plane.n
        phi = r @ n - h.plane.offset - h.radius
        return r, phi, rd @ n

    def _init_modes(self, x):
        h = self.hard
        if h.initialized:
            return
        q, v = x[: self.nq], x[self.nq :]
        r, phi, _ = self._gaps(q, v)
        if h.initially_active is None:
            h.active = phi <= h.touch_tol
        else:
            h.active = np.array([fr in h.initially_active for fr in h.frames])
        h.anchors = r.copy()
        h.initialized = True

    def discrete_update(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Touchdown (activate, impact map), release (negative normal force); logs signals."""
        h = self.hard
        if h is None:
            return x
        self._init_modes(x)
        nq = self.nq
        q, v = x[:nq], x[nq:]
        r, phi, phid = self._gaps(q, v)
        new = (~h.active) & (phi <= 0.0) & (phid < 0.0)
        if new.any():
            for i in np.flatnonzero(new):
                h.anchors[i] = r[i] - (phi[i]) * h.plane.n  # on the surface below the point
                h.events.append((t, "touchdown", str(h.frames[i])))
            h.active = h.active | new
            frames = [fr for fr, a in zip(h.frames, h.active) if a]
            v = impact_map(self.model, q, v, frames, h.axes)
            x = np.concatenate([q, v])
        forces = np.zeros((len(h.frames), len(h.axes)))
        if h.active.any():
            tau = self.joint_torques(t, x, u)
            fext = self._fext(t, q, v)
            rows = ["xyz".index(c) for c in h.axes.lower()]
            n_rows = h.plane.n[rows]
            while h.active.any():
                idx = np.flatnonzero(h.active)
                frames = [h.frames[i] for i in idx]
                _, F = constrained_forward_dynamics(self.model, q, v, tau, frames, h.baumgarte,
                                                    anchors=h.anchors[idx], axes=h.axes,
                                                    f_ext=fext, passive=self.damping)
                fn = F @ n_rows
                if not h.release or fn.min() >= -h.force_tol:
                    forces[idx] = F
                    break
                k = idx[int(np.argmin(fn))]
                h.active[k] = False
                h.events.append((t, "release", str(h.frames[k])))
        self.signals = {"contact_active": h.active.astype(float), "contact_force": forces,
                        "contact_gap": phi}
        return x

    # -- energy -----------------------------------------------------------------------
    def energy(self, x: np.ndarray) -> np.ndarray:
        """E = ½ vᵀ M(q) v + U(q), U = −m g·r_com (..., ): kinetic plus gravitational energy.

        >>> import numpy as np, robodyn as rd
        >>> s = RobotSystem(rd.models.pendulum())
        >>> float(s.energy(s.state([np.pi / 2]))).__round__(9)   # tip at z = 0
        0.0
        """
        from robodyn.kinematics.com import center_of_mass

        x = np.asarray(x, dtype=float)
        q, v = x[..., : self.nq], x[..., self.nq :]
        M = mass_matrix(self.model, q)
        T = 0.5 * np.einsum("...i,...ij,...j->...", v, M, v)
        U = -self.model.total_mass * (center_of_mass(self.model, q) @ self.model.gravity)
        return T + U
