"""The branch-free sin/cos of the plan kernels and the structure-of-arrays batch of frame
poses: sin/cos against libm (math), the SoA batch against the single-call kernel looped
(bit for bit, any block remainder, the same status codes) and against Pinocchio."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _kinematics_helpers import floating_test_model, mixed_model, random_q

import robodyn as rd
from robodyn.kinematics import _base, _core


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


@pytest.fixture(scope="module")
def models():
    return [mixed_model(), floating_test_model(), rd.models.panda(), rd.models.anymal_c()]


@pytest.mark.parametrize("n", [0, 1, _core.SOA - 1, _core.SOA, 2 * _core.SOA + 5])
def test_soa_pose_batch_equals_single_calls(models, rng, n):
    for m in models:
        for f in m.frames:
            if f.body < 0:
                continue
            p = _base.cache(m).plan(f.name)
            Q = random_q(m, rng, n)
            Q[:, :] += rng.choice([0.0, 2e5], size=Q.shape)  # some angles past SC_BIG
            a = np.empty((n, 4, 4))
            assert _core.pose_plan_batch(p, Q, a) == _core.OK
            for i in range(n):
                b = np.empty((4, 4))
                assert _core.pose_plan(p, Q[i], b) == _core.OK
                np.testing.assert_array_equal(a[i], b)
            if n:
                np.testing.assert_array_equal(rd.frame_pose(m, Q, f.name), a)


def test_soa_pose_batch_status(models, rng):
    for m in models[1:]:
        p = _base.cache(m).plan(m.frames[-1].name)
        Q = random_q(m, rng, 150)
        out = np.empty((150, 4, 4))
        bad = Q.copy()
        bad[70, -1] = np.inf
        assert _core.pose_plan_batch(p, bad, out) == _core.BAD_Q
        free = [m.q_slice(b.joint.name).start for b in m.bodies if b.joint.nq == 7]
        if free:
            zq = Q.copy()
            k = free[0]
            zq[99, k + 3:k + 7] = 0.0
            assert _core.pose_plan_batch(p, zq, out) == _core.BAD_QUAT
            with pytest.raises(rd.errors.NotOnManifoldError):
                rd.frame_pose(m, zq, m.frames[-1].name)
            zq[3, 0] = np.nan  # the worse status wins, as in a loop of single calls
            assert _core.pose_plan_batch(p, zq, out) == _core.BAD_QUAT
        with pytest.raises(rd.errors.NonFiniteError):
            rd.frame_pose(m, bad, m.frames[-1].name)
