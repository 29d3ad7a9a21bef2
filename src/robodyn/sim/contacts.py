"""Contact models for :class:`~robodyn.sim.robot.RobotSystem`: planes, soft and hard contacts.

A :class:`Plane` is the surface n·r = d (unit normal n pointing out of the
obstacle, into free space); a contact point at r (a sphere of radius ρ
around a frame origin) has the gap φ = n·r − d − ρ (φ < 0: penetration).

**Soft contact** (penalty, a spring-damper with regularized Coulomb friction,
e.g. the course's wall K = 1000, D = 2√K):

    f_n = max(0, −K φ − D φ̇) (only while φ < 0),
    f_t = −μ f_n v_t / √(‖v_t‖² + ε²),   τ_c = Σ J_P,iᵀ (f_n n + f_t).

**Hard contact** (:class:`HardContacts`): active contacts are sticking point
contacts solved with the KKT system of
:func:`robodyn.dynamics.constrained.constrained_forward_dynamics` (Baumgarte
k_p, k_d); after each step, a contact point that reached the surface
(φ ≤ 0 while approaching) becomes active and the impact map
u⁺ = (I − M⁻¹J_cᵀ(J_c M⁻¹J_cᵀ)⁻¹J_c) u⁻ is applied; an active contact whose
normal force would be negative is released (unilateral contact; the most
negative first, then the rest re-solved). Friction cones are not enforced:
active contacts stick.

>>> import numpy as np
>>> ground = Plane.ground()
>>> float(ground.gap(np.array([0.3, 0.0, -0.01])))
-0.01
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError
from robodyn.model.model import Model

__all__ = ["HardContacts", "Plane", "SoftContact"]


@dataclass(frozen=True)
class Plane:
    """The surface n·r = offset; ``normal`` (3,) points into free space (normalized here).

    >>> Plane.wall(0.8).gap(np.array([0.7, 0.0, 0.0])).round(6)      # 0.1 m before the wall
    np.float64(0.1)
    """

    normal: tuple = (0.0, 0.0, 1.0)
    offset: float = 0.0

    def __post_init__(self):
        n = np.asarray(self.normal, dtype=float).reshape(-1)
        nn = float(np.linalg.norm(n)) if n.shape == (3,) else 0.0
        if not nn > 0:
            raise InputError(f"normal must be a non-zero 3-vector, got {self.normal!r}")
        object.__setattr__(self, "normal", tuple(n / nn))
        object.__setattr__(self, "offset", float(self.offset))

    @classmethod
    def ground(cls, height: float = 0.0) -> Plane:
        """The floor z = height, normal +z."""
        return cls((0.0, 0.0, 1.0), height)

    @classmethod
    def wall(cls, x: float, facing: float = -1.0) -> Plane:
        """A wall x = const facing −x (the robot on the x < wall side) or +x (facing=+1)."""
        s = 1.0 if facing > 0 else -1.0
        return cls((s, 0.0, 0.0), s * x)

    @property
    def n(self) -> np.ndarray:
        return np.asarray(self.normal)

    def gap(self, r: np.ndarray) -> np.ndarray:
        """φ = n·r − offset of points r (..., 3)."""
        return np.asarray(r) @ self.n - self.offset

    def project(self, r: np.ndarray) -> np.ndarray:
        """The closest points on the plane to r (..., 3)."""
        return r - self.gap(r)[..., None] * self.n


def _frame_list(frames) -> tuple:
    if isinstance(frames, str | int):
        frames = [frames]
    frames = tuple(frames)
    if not frames:
        raise InputError("frames must name at least one contact frame")
    return frames


@dataclass
class SoftContact:
    """Spring-damper contact of points (frame origins, spheres of ``radius``) with a plane.

    ``stiffness`` K [N/m], ``damping`` D [N s/m], ``friction`` μ (0: none),
    ``eps`` [m/s] regularizes Coulomb friction near zero slip. Works on
    batches of states.
    """

    frames: tuple
    plane: Plane = field(default_factory=Plane.ground)
    stiffness: float = 1e4
    damping: float = 2 * math.sqrt(1e4)
    friction: float = 0.0
    radius: float = 0.0
    eps: float = 1e-3

    def __post_init__(self):
        self.frames = _frame_list(self.frames)
        if self.stiffness < 0 or self.damping < 0 or self.friction < 0 or self.eps <= 0:
            raise InputError("stiffness, damping and friction must be non-negative and eps "
                             "positive")

    def forces(self, model: Model, q: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(F (..., n_c, 3) world-frame contact forces on the robot, J_P (..., n_c, 3, nv))."""
        from robodyn.kinematics.forward import frame_pose
        from robodyn.kinematics.jacobians import frame_jacobian

        n = self.plane.n
        Fs, Js = [], []
        for fr in self.frames:
            r = frame_pose(model, q, fr)[..., :3, 3]
            J = frame_jacobian(model, q, fr)[..., :3, :]
            rd = np.einsum("...ij,...j->...i", J, v)
            phi = r @ n - self.plane.offset - self.radius
            phid = rd @ n
            fn = np.where(phi < 0.0, np.maximum(0.0, -self.stiffness * phi
                                                - self.damping * phid), 0.0)
            F = fn[..., None] * n
            if self.friction:
                vt = rd - phid[..., None] * n
                s = np.sqrt(np.einsum("...i,...i->...", vt, vt) + self.eps ** 2)
                F = F - (self.friction * fn / s)[..., None] * vt
            Fs.append(F)
            Js.append(J)
        return np.stack(Fs, axis=-2), np.stack(Js, axis=-3)

    def generalized_force(self, model: Model, q: ArrayLike, v: ArrayLike) -> np.ndarray:
        """τ_c (..., nv) = Σ_i J_P,iᵀ F_i."""
        F, J = self.forces(model, q, v)
        return np.einsum("...cij,...ci->...j", J, F)


@dataclass
class HardContacts:
    """Unilateral sticking point contacts of ``frames`` with ``plane`` (see the module doc).

    ``baumgarte`` (k_p, k_d): the course's (10, 2√10); ``axes``: the world axes
    a contact constrains ("xyz"; "xz" for a planar robot); ``radius``: foot
    sphere radius; ``initially_active``: frames active from the start, anchored
    where they are (None: those within ``touch_tol`` of the plane);
    ``release``: let contacts go when their normal force turns negative.
    The mode (active set, anchors) lives here and is reset by ``reset()``.
    """

    frames: tuple
    plane: Plane = field(default_factory=Plane.ground)
    baumgarte: tuple = (10.0, 2 * math.sqrt(10.0))
    axes: str = "xyz"
    radius: float = 0.0
    initially_active: tuple | None = None
    release: bool = True
    touch_tol: float = 1e-6
    force_tol: float = 1e-9

    def __post_init__(self):
        self.frames = _frame_list(self.frames)
        if self.initially_active is not None:
            ia = _frame_list(self.initially_active) if self.initially_active else ()
            bad = [f for f in ia if f not in self.frames]
            if bad:
                raise InputError(f"initially_active {bad} are not among frames {self.frames}")
            self.initially_active = ia
        self.reset()

    def reset(self) -> None:
        self.active = np.zeros(len(self.frames), dtype=bool)
        self.anchors = np.zeros((len(self.frames), 3))
        self.initialized = False
        self.events: list[tuple[float, str, str]] = []  # (t, "touchdown"/"release", frame)
