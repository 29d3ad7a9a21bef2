"""The branch-free sin/cos of the plan kernels and the structure-of-arrays batches of frame
poses, frame Jacobians and forward kinematics (``kinematics._soa``): sin/cos against libm
(math), the batches against the single-call kernels looped (checked against Pinocchio in
test_pinocchio.py): bit for bit, any block remainder, the same status codes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _kinematics_helpers import floating_test_model, mixed_model, random_q

import robodyn as rd
from robodyn.kinematics import _base, _core, _soa


def _sincos(x):
    s, c = np.empty_like(x), np.empty_like(x)
    _core.sincos_array(x, s, c)
    return s, c


def test_sincos_against_libm(rng):
    k = rng.integers(-40, 40, 2000)
    x = np.concatenate([
        rng.uniform(-20.0, 20.0, 20000),
        k * (np.pi / 2) + rng.uniform(-1e-9, 1e-9, k.size),  # near the reduction's seams
        k * (np.pi / 4),
        [0.0, -0.0, 1e-300, -5e-324, np.pi, -np.pi, 0.7853981633974483, 99999.9, -1e5],
        rng.uniform(-1e5, 1e5, 2000),
    ])
    s, c = _sincos(x)
    ms = np.array([math.sin(v) for v in x])
    mc = np.array([math.cos(v) for v in x])
    # within one rounding of a result of magnitude ≤ 1 (and exact for most arguments)
    assert np.abs(s - ms).max() <= 2.3e-16
    assert np.abs(c - mc).max() <= 2.3e-16
    assert (s == ms).mean() > 0.75 and (c == mc).mean() > 0.75
    assert s[-2009] == 0.0 and math.copysign(1.0, s[-2008]) == -1.0  # ±0 keep their sign
    assert c[-2009] == c[-2008] == 1.0


def test_sincos_beyond_the_polynomial_range_is_libm():
    x = np.array([1e5 + 1.0, -3e7, 1e300, np.inf, np.nan])
    s, c = _sincos(x)
    np.testing.assert_array_equal(s[:3], np.sin(x[:3]))
    np.testing.assert_array_equal(c[:3], np.cos(x[:3]))
    assert np.isnan(s[3:]).all() and np.isnan(c[3:]).all()


def _bits(a):
    """The bit patterns of a float64 array (so that -0.0 != 0.0 and NaN == NaN)."""
    return np.ascontiguousarray(a).view(np.int64)


def _first_bad(batch, loop):
    """Index of the first configuration whose batch result differs in a bit (or None)."""
    assert batch.shape == loop.shape
    d = (_bits(batch) != _bits(loop)).reshape(len(batch), -1).any(axis=1) if len(batch) else ()
    return int(np.argmax(d)) if np.any(d) else None


SIZES = [0, 1, _soa.SOA - 1, _soa.SOA, 2 * _soa.SOA + 5]


@pytest.fixture(scope="module")
def models():
    """Hand-made trees with every joint kind (a free joint below a revolute one, a fixed
    joint with a rotation, unaligned axes, a frame on the world), a floating base, the
    course's IRB 120 and example-robot-data robots (Panda, UR5, ANYmal C, Solo12)."""
    ms = [mixed_model(), floating_test_model(), rd.models.irb120()]
    for name in ("panda", "ur5", "anymal_c", "solo12"):
        try:
            ms.append(getattr(rd.models, name)())
        except rd.errors.RobodynError:  # pragma: no cover - example-robot-data missing
            pass
    return ms


def _frames(m):
    """Every frame of a small model; of a robot, a few (end effectors / feet and one
    frame halfway up each chain)."""
    names = [f.name for f in m.frames if f.body >= 0]
    if len(names) <= 12:
        return names
    return names[::max(1, len(names) // 8)] + names[-2:]


def _configs(m, rng, n):
    Q = random_q(m, rng, n)
    Q += rng.choice([0.0, 0.0, 0.0, 2e5], size=Q.shape)  # some angles past SC_BIG (libm)
    return Q


@pytest.mark.parametrize("n", SIZES)
def test_soa_pose_batch_equals_single_calls(models, rng, n):
    for m in models:
        for f in _frames(m):
            p = _base.cache(m).plan(f)
            Q = _configs(m, rng, n)
            a = np.empty((n, 4, 4))
            assert _soa.pose_plan_batch(p, Q, a) == _core.OK
            b = np.empty((n, 4, 4))
            for i in range(n):
                assert _core.pose_plan(p, Q[i], b[i]) == _core.OK
            assert _first_bad(a, b) is None, (m.name, f, n, _first_bad(a, b))
            if n:
                np.testing.assert_array_equal(_bits(rd.frame_pose(m, Q, f)), _bits(a))


@pytest.mark.parametrize("n", SIZES)
def test_soa_jacobian_batch_equals_single_calls(models, rng, n):
    """Every reference, frame origins and body points: bit for bit (the signs of zeros
    included) against the single-call kernel and the public function in a loop."""
    for m in models:
        c = _base.cache(m)
        for f in _frames(m):
            Q = _configs(m, rng, n)
            plans = [(c.plan(f), None), (c.point_plan(f, (0.1, -0.2, 0.05)), (0.1, -0.2, 0.05))]
            for p, point in plans:
                for ref, code in _base.REFERENCES.items():
                    a = np.empty((n, 6, m.nv))
                    assert _soa.jac_plan_batch(p, Q, code, a) == _core.OK
                    b = np.empty((n, 6, m.nv))
                    for i in range(n):
                        assert _core.jac_plan(p, Q[i], code, b[i]) == _core.OK
                    assert _first_bad(a, b) is None, (m.name, f, ref, point, n, _first_bad(a, b))
                    if n and ref != "world_aligned":
                        np.testing.assert_array_equal(
                            _bits(rd.frame_jacobian(m, Q, f, ref, point=point)), _bits(a))
            if n:
                loop = np.stack([rd.frame_jacobian(m, x, f) for x in Q])
                np.testing.assert_array_equal(_bits(rd.frame_jacobian(m, Q, f)), _bits(loop))


@pytest.mark.parametrize("n", SIZES)
def test_soa_fk_batch_equals_single_calls(models, rng, n):
    for m in models:
        c = _base.cache(m)
        Q = _configs(m, rng, n)
        a = np.empty((n, m.nbodies, 4, 4))
        assert _soa.fk_plan_batch(c.fkplan, Q, a) == _core.OK
        b = np.empty((n, m.nbodies, 4, 4))
        for i in range(n):
            assert _core.fk_plan(c.fkplan, Q[i], b[i]) == _core.OK
        assert _first_bad(a, b) is None, (m.name, n, _first_bad(a, b))
        if n:
            loop = np.stack([rd.forward_kinematics(m, x).body_poses for x in Q])
            np.testing.assert_array_equal(_bits(rd.forward_kinematics(m, Q).body_poses),
                                          _bits(loop))


def test_soa_batches_take_any_input_layout(models, rng):
    """Non-contiguous, Fortran-ordered, read-only and multi-dimensional q give the results of
    the contiguous batch."""
    for m in models[1:4]:
        f = _frames(m)[-1]
        Q = _configs(m, rng, 70)
        wide = np.zeros((70, 2 * m.nq))
        wide[:, ::2] = Q
        ro = Q.copy()
        ro.flags.writeable = False
        for fn in (lambda q, m=m, f=f: rd.frame_pose(m, q, f),
                   lambda q, m=m, f=f: rd.frame_jacobian(m, q, f, "local"),
                   lambda q, m=m: rd.forward_kinematics(m, q).body_poses):
            ref = fn(Q)
            for q in (wide[:, ::2], np.asfortranarray(Q), ro, Q[::-1][::-1]):
                np.testing.assert_array_equal(_bits(fn(q)), _bits(ref))
            np.testing.assert_array_equal(_bits(fn(Q.reshape(7, 10, m.nq))),
                                          _bits(ref.reshape(7, 10, *ref.shape[1:])))


def _kernels(m):
    c = _base.cache(m)
    free = [i for i, b in enumerate(m.bodies) if b.joint.nq == 7]
    f = m.frames[-1].name  # a frame below the free joint, if there is one
    for fr in m.frames:
        if free and fr.body >= 0 and free[0] in c.spec(fr.name)[14:]:
            f = fr.name
    p = c.plan(f)
    return [
        (lambda Q: _soa.pose_plan_batch(p, Q, np.empty((len(Q), 4, 4))),
         lambda q: _core.pose_plan(p, q, np.empty((4, 4))), lambda Q: rd.frame_pose(m, Q, f)),
        (lambda Q: _soa.jac_plan_batch(p, Q, 1, np.empty((len(Q), 6, m.nv))),
         lambda q: _core.jac_plan(p, q, 1, np.empty((6, m.nv))),
         lambda Q: rd.frame_jacobian(m, Q, f, "local")),
        (lambda Q: _soa.fk_plan_batch(c.fkplan, Q, np.empty((len(Q), m.nbodies, 4, 4))),
         lambda q: _core.fk_plan(c.fkplan, q, np.empty((m.nbodies, 4, 4))),
         lambda Q: rd.forward_kinematics(m, Q)),
    ]


def test_soa_batch_status(models, rng):
    """NaN, infinity and a zero quaternion: the status of the loop of single calls (the
    worst one) and the exceptions of the single path."""
    for m in models:
        Q = _configs(m, rng, 150)
        free = [m.q_slice(b.joint.name).start for b in m.bodies if b.joint.nq == 7]
        for batch, single, public in _kernels(m):
            assert batch(Q) == _core.OK
            bad = Q.copy()
            bad[70, -1] = np.inf
            bad[140, 0] = np.nan
            assert batch(bad) == _core.BAD_Q == max(single(x) for x in bad)
            with pytest.raises(rd.errors.NonFiniteError):
                public(bad)
            if free:
                zq = Q.copy()
                k = free[0]
                zq[99, k + 3:k + 7] = 0.0
                assert batch(zq) == _core.BAD_QUAT == max(single(x) for x in zq)
                with pytest.raises(rd.errors.NotOnManifoldError):
                    public(zq)
                zq[3, 0] = np.nan  # the worse status wins, as in a loop of single calls
                assert batch(zq) == _core.BAD_QUAT == max(single(x) for x in zq)
                zq[99, k + 3] = 1e-160  # norm² underflows below 1e-300: zero, as in _record
                assert batch(zq[98:100]) == _core.BAD_QUAT == single(zq[99])
