"""Perturbed copies of a model: wrong masses and centres of mass, for robustness studies.

A model-based controller built on an estimate M̂, b̂, ĝ that differs from the
plant's M, b, g no longer cancels the dynamics exactly. These functions make such
an estimate: body i's mass and rotational inertia scaled by s_i (a uniformly
denser or lighter body, m_i → s_i m_i, Θ_i → s_i Θ_i) and its centre of mass moved
by Δr_i (body frame). Joints, frames, armature and damping are unchanged.

>>> import numpy as np, robodyn as rd
>>> m = rd.models.irb120()
>>> heavy = perturb_inertias(m, mass_scale=1.2)
>>> round(heavy.total_mass / m.total_mass, 12)
1.2
>>> q = np.array([0.1, 0.3, -0.2, 0.4, 0.6, 0.1])
>>> bool(np.allclose(rd.gravity_forces(heavy, q), 1.2 * rd.gravity_forces(m, q)))
True
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from robodyn._typing import ArrayLike, Seed
from robodyn.errors import InputError
from robodyn.model.inertia import Inertia
from robodyn.model.model import Model

__all__ = ["perturb_inertias", "random_inertia_error"]


def _per_body(value, model: Model, name: str, shape: tuple, default: float) -> np.ndarray:
    nb = model.nbodies
    if isinstance(value, dict):
        out = np.full((nb, *shape), default, dtype=float)
        for body, v in value.items():
            out[model.body_index(body)] = np.broadcast_to(np.asarray(v, dtype=float), shape)
        return out
    a = np.asarray(default if value is None else value, dtype=float)
    try:
        out = np.array(np.broadcast_to(a, (nb, *shape)), dtype=float)
    except ValueError:
        raise InputError(f"{name} must be a scalar, {shape or '()'}, ({nb}, *{shape}) or a "
                         f"dict {{body: value}}, got shape {a.shape}") from None
    if not np.isfinite(out).all():
        raise InputError(f"{name} contains NaN or infinity")
    return out


def perturb_inertias(model: Model, mass_scale: ArrayLike | Mapping[str, float] = 1.0,
                     com_shift: ArrayLike | None = None) -> Model:
    """A copy of ``model`` with m_i → s_i m_i, Θ_i → s_i Θ_i and B_r_BS,i → B_r_BS,i + Δr_i.

    ``mass_scale`` s: a scalar, one per body (nb,), or ``{body name: s}`` (others 1);
    ``com_shift`` Δr [m] in each body's frame: (3,) for every body, (nb, 3), or
    ``{body name: (3,)}``. Scales must be positive.

    >>> import robodyn as rd
    >>> m = rd.models.planar_2r()
    >>> p = perturb_inertias(m, {m.body_names[-1]: 0.8}, {m.body_names[-1]: [0.01, 0, 0]})
    >>> round(p.bodies[-1].inertia.mass / m.bodies[-1].inertia.mass, 12)
    0.8
    >>> perturb_inertias(m, -1.0)
    Traceback (most recent call last):
    ...
    robodyn.errors.InputError: mass_scale must be positive, got -1.0
    """
    s = _per_body(mass_scale, model, "mass_scale", (), 1.0)
    if (s <= 0).any():
        bad = s[s <= 0][0]
        raise InputError(f"mass_scale must be positive, got {bad}")
    dr = _per_body(com_shift, model, "com_shift", (3,), 0.0)
    bodies = []
    for i, b in enumerate(model.bodies):
        I = b.inertia
        new = Inertia(I.mass * s[i], I.com + dr[i], I.inertia * s[i])
        bodies.append(dataclasses.replace(b, inertia=new))
    return Model(f"{model.name} (perturbed)", bodies, model.frames, model.gravity,
                 visuals=model.visuals)


def random_inertia_error(model: Model, mass_error: float = 0.2, com_error: float = 0.0,
                         rng: Seed | None = None) -> Model:
    """A randomly perturbed copy: s_i uniform in [1 − ε_m, 1 + ε_m], Δr_i uniform in
    [−ε_r, ε_r]³ [m] (``mass_error`` ε_m < 1, ``com_error`` ε_r ≥ 0; ``rng`` a seed or
    Generator).

    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> p = random_inertia_error(m, 0.2, 0.01, rng=0)
    >>> all(0.8 <= b.inertia.mass / a.inertia.mass <= 1.2
    ...     for a, b in zip(m.bodies, p.bodies) if a.inertia.mass > 0)
    True
    """
    em, er = float(mass_error), float(com_error)
    if not 0.0 <= em < 1.0:
        raise InputError(f"mass_error must be in [0, 1), got {mass_error!r}")
    if not (np.isfinite(er) and er >= 0.0):
        raise InputError(f"com_error must be finite and non-negative, got {com_error!r}")
    gen = np.random.default_rng(rng)
    nb = model.nbodies
    return perturb_inertias(model, gen.uniform(1.0 - em, 1.0 + em, nb),
                            gen.uniform(-er, er, (nb, 3)))
