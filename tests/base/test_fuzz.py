"""A small seeded fuzz campaign over the public numeric entry points (issue 19).

Every call with arbitrary shapes, dtypes, NaN/∞, huge and tiny magnitudes, empty batches,
read-only and non-contiguous arrays must either raise a :class:`robodyn.errors.RobodynError`
or return finite output (orthonormal where the output is a rotation). Anything else — a
foreign exception, a RuntimeWarning, a NaN result — fails the test. CI-sized: derandomized,
a bounded number of examples per entry point (``ROBODYN_FUZZ_EXAMPLES=1200`` for a long run
of ≈ 21,000 cases).
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import robodyn as rd
from robodyn import spatial as sp
from robodyn.errors import RobodynError

EXAMPLES = int(os.environ.get("ROBODYN_FUZZ_EXAMPLES", "140"))
"""Examples per test: 140 in CI (≈ 2,500 cases); a long run sets ROBODYN_FUZZ_EXAMPLES."""
FUZZ = settings(max_examples=EXAMPLES, derandomize=True, deadline=None, database=None,
                suppress_health_check=list(HealthCheck))

VALUES = st.sampled_from([0.0, 1.0, -0.5, 0.3, 2.0, np.pi, 1e-300, -1e-300, 1e-12, 1e12,
                          1e100, -1e100, 1e300, np.nan, np.inf, -np.inf])
BATCHES = st.sampled_from([(), (), (), (0,), (2,), (1, 2)])


@st.composite
def arrays(draw, tail: tuple[int, ...]):
    """An argument meant to have trailing shape ``tail``: usually right, sometimes not."""
    batch = draw(BATCHES)
    if draw(st.integers(0, 9)) == 0:  # a wrong trailing shape
        tail = draw(st.sampled_from([(), (1,), (tail[-1] + 1,) if tail else (2,), (0,)]))
    shape = (*batch, *tail)
    n = int(np.prod(shape, dtype=np.int64))
    kind = draw(st.sampled_from(["normal"] * 5 + ["scaled"] + ["special"] * 3 + ["mixed"]))
    if kind in ("normal", "scaled"):
        seed = draw(st.integers(0, 2**31))
        a = np.random.default_rng(seed).normal(size=shape)
        if kind == "scaled":  # finite but huge or tiny: overflow and underflow inside
            a = a * draw(st.sampled_from([1e-300, 1e-160, 1e50, 1e100, 1e160, 1e200, 1e300]))
    else:
        vals = draw(st.lists(VALUES, min_size=n, max_size=n)) if n else []
        a = np.array(vals, dtype=float).reshape(shape)
        if kind == "mixed" and n:
            a = a + np.random.default_rng(n).normal(size=shape)
    a = np.array(a, dtype=float)  # an ndarray also when 0-d
    form = draw(st.sampled_from(["array"] * 5 + ["list", "int", "float32", "complex",
                                                  "bool", "readonly", "strided", "text"]))
    if form == "list":
        return a.tolist()
    if form == "int":
        with np.errstate(invalid="ignore"):
            return np.nan_to_num(a, posinf=3.0, neginf=-3.0).clip(-1e9, 1e9).astype(np.int64)
    if form == "float32":
        with np.errstate(over="ignore"):
            return a.astype(np.float32)
    if form == "complex":
        return a + 1j
    if form == "bool":
        return a > 0
    if form == "readonly":
        a.flags.writeable = False
        return a
    if form == "strided" and a.ndim:
        b = np.repeat(a, 2, axis=-1)[..., ::2]
        assert not b.flags.c_contiguous or b.size <= 1
        return b
    if form == "text":
        return np.array(a, dtype=str)
    return a


def _check_outcome(call):
    """Run ``call``: a RobodynError is fine; else every float in the result is finite."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            res = call()
        except RobodynError:
            return None
    for out in _arrays_in(res):
        if out.dtype.kind == "f":
            assert np.isfinite(out).all(), f"non-finite output {out!r}"
    return res


def _arrays_in(res):
    if isinstance(res, np.ndarray):
        yield res
    elif isinstance(res, tuple | list):
        for r in res:
            yield from _arrays_in(r)
    elif hasattr(res, "body_poses"):
        yield res.body_poses
    elif isinstance(res, float | int):
        yield np.asarray(res, dtype=float)


def _assert_rotation(C):
    if C is not None and np.size(C):
        C = np.asarray(C)
        G = np.swapaxes(C, -1, -2) @ C
        assert np.abs(G - np.eye(3)).max() < 1e-6


_ROT = {"rotvec_to_rotmat": (sp.rotvec_to_rotmat, (3,)), "quat_to_rotmat": (sp.quat_to_rotmat,
        (4,)), "rotz": (sp.rotz, ()), "euler_zyx_to_rotmat": (sp.euler_to_rotmat, (3,))}
_OTHER = {"skew": (sp.skew, (3,)), "rotvec_to_quat": (sp.rotvec_to_quat, (3,)),
          "quat_normalize": (sp.quat_normalize, (4,)), "quat_log": (sp.quat_log, (4,)),
          "rotmat_to_quat": (sp.rotmat_to_quat, (3, 3)),
          "rotmat_to_rotvec": (sp.rotmat_to_rotvec, (3, 3)),
          "transform_inverse": (sp.transform_inverse, (4, 4)), "se3_exp": (sp.se3_exp, (6,)),
          "se3_log": (sp.se3_log, (4, 4))}


@pytest.mark.parametrize("name", sorted(_ROT))
@FUZZ
@given(data=st.data())
def test_fuzz_rotation_producers(name, data):
    f, tail = _ROT[name]
    x = data.draw(arrays(tail))
    if name == "euler_zyx_to_rotmat":
        _assert_rotation(_check_outcome(lambda: f(x, "zyx")))
    else:
        _assert_rotation(_check_outcome(lambda: f(x)))


@pytest.mark.parametrize("name", sorted(_OTHER))
@FUZZ
@given(data=st.data())
def test_fuzz_spatial(name, data):
    f, tail = _OTHER[name]
    x = data.draw(arrays(tail))
    _check_outcome(lambda: f(x))


@FUZZ
@given(data=st.data())
def test_fuzz_two_argument_spatial(data):
    f, ta, tb = data.draw(st.sampled_from([(sp.quat_multiply, (4,), (4,)),
                                           (sp.transform_compose, (4, 4), (4, 4)),
                                           (sp.rotation_error, (3, 3), (3, 3)),
                                           (sp.homogeneous, (3, 3), (3,)),
                                           (sp.transform_point, (4, 4), (3,)),
                                           (sp.quat_rotate, (4,), (3,))]))
    x, y = data.draw(arrays(ta)), data.draw(arrays(tb))
    _check_outcome(lambda: f(x, y))  # homogeneous does not check C (documented)


@FUZZ
@given(data=st.data())
def test_fuzz_inverse_kinematics(data, irb):
    target = data.draw(arrays((4, 4)))
    q0 = data.draw(st.one_of(st.none(), arrays((irb.nq,))))
    res = _check_outcome(lambda: rd.inverse_kinematics(irb, "ee", target, q0=q0, restarts=0,
                                                       max_iterations=5))
    if res is not None:
        assert np.isfinite(res.q).all()


@pytest.mark.parametrize("which", ["irb", "floating"])
@FUZZ
@given(data=st.data())
def test_fuzz_model_entry_points(which, data, request):
    m = request.getfixturevalue(which)
    q = data.draw(arrays((m.nq,)))
    v = data.draw(arrays((m.nv,)))
    a = data.draw(arrays((m.nv,)))
    frame = m.frame_names[-1]
    fn = data.draw(st.sampled_from(["frame_pose", "frame_jacobian", "mass_matrix", "rnea",
                                    "aba", "gravity_forces", "integrate", "difference",
                                    "center_of_mass", "forward_kinematics"]))
    calls = {
        "frame_pose": lambda: rd.frame_pose(m, q, frame),
        "frame_jacobian": lambda: rd.frame_jacobian(m, q, frame),
        "mass_matrix": lambda: rd.mass_matrix(m, q),
        "rnea": lambda: rd.rnea(m, q, v, a),
        "aba": lambda: rd.aba(m, q, v, a),
        "gravity_forces": lambda: rd.gravity_forces(m, q),
        "integrate": lambda: rd.integrate(m, q, v, data.draw(st.sampled_from(
            [0.01, 0.0, -1.0, np.nan, np.inf, 1e300]))),
        "difference": lambda: rd.difference(m, q, q),
        "center_of_mass": lambda: rd.center_of_mass(m, q),
        "forward_kinematics": lambda: rd.forward_kinematics(m, q),
    }
    res = _check_outcome(calls[fn])
    if fn == "mass_matrix" and res is not None and res.size:
        np.testing.assert_allclose(res, np.swapaxes(res, -1, -2), rtol=1e-9, atol=1e-9)
    if fn == "frame_pose" and res is not None:
        _assert_rotation(res[..., :3, :3])


class _Decay:
    """ẋ = −x + u (cheap, pure Python)."""

    nx, nu = 2, 1

    def f(self, t, x, u):
        return -x + u[0]


@FUZZ
@given(data=st.data())
def test_fuzz_simulate_arguments(data):
    times = st.sampled_from([0.1, 0.05, 0.0, -1.0, 1e-300, 1e13, np.nan, np.inf, 1e300])
    t_final, dt = data.draw(times), data.draw(st.sampled_from([0.01, 0.05, 0.0, -0.01,
                                                               np.nan, np.inf, 1e-300]))
    x0 = data.draw(arrays((2,)))
    integ = data.draw(st.sampled_from(["rk4", "euler", "dopri5", "rk4-adaptive", "bogus"]))
    log_every = data.draw(st.sampled_from([1, 2, 0, -3]))
    res = _check_outcome(lambda: rd.sim.simulate(_Decay(), x0, t_final, dt, integrator=integ,
                                                 log_every=log_every, progress=False))
    if res is not None:
        assert np.isfinite(res.x).all() and np.isfinite(res.t).all()
        assert (np.diff(res.t) > 0).all()
