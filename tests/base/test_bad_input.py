"""Bad numeric input gets a robodyn error, never a silent wrong answer or a foreign exception
(issue 19: findings 5–10, complex input and empty batches)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import robodyn as rd
from robodyn import spatial as sp
from robodyn.errors import InputError, NonFiniteError, NotOnManifoldError, ShapeError


# -- finding 5: out buffers of the wrong dtype ------------------------------------------------
@pytest.mark.parametrize("q", [[0.1] * 6, (0.1,) * 6, np.ones(6, dtype=int)])
def test_frame_pose_refuses_int_out_for_any_q(irb, q):
    out = np.zeros((4, 4), int)
    with pytest.raises(ShapeError, match="float64"):
        rd.frame_pose(irb, q, "ee", out=out)
    assert not out.any()  # nothing was written


def test_frame_pose_refuses_float32_and_read_only_out(irb):
    with pytest.raises(ShapeError, match="float64"):
        rd.frame_pose(irb, [0.1] * 6, "ee", out=np.zeros((4, 4), np.float32))
    ro = np.zeros((4, 4))
    ro.flags.writeable = False
    with pytest.raises(ShapeError, match="read-only"):
        rd.frame_pose(irb, [0.1] * 6, "ee", out=ro)


def test_frame_pose_good_out_matches_plain_call(irb):
    q = [0.1, -0.2, 0.3, 0.4, -0.5, 0.6]
    out = np.zeros((4, 4))
    assert rd.frame_pose(irb, q, "ee", out=out) is out
    np.testing.assert_array_equal(out, rd.frame_pose(irb, np.array(q), "ee"))


# -- findings 6 and 7: integrate -----------------------------------------------------------
@pytest.mark.parametrize("dt", [float("nan"), float("inf"), -float("inf")])
def test_integrate_refuses_non_finite_dt(irb, dt):
    with pytest.raises(NonFiniteError, match="dt"):
        rd.integrate(irb, irb.neutral(), np.ones(6), dt)


def test_integrate_refuses_non_numeric_dt(irb):
    with pytest.raises(InputError, match="dt"):
        rd.integrate(irb, irb.neutral(), np.ones(6), "fast")


def test_integrate_refuses_overflowing_step(irb):
    with pytest.raises(NonFiniteError, match="v \\* dt"):
        rd.integrate(irb, irb.neutral(), np.full(6, 1e300), 1e10)


def test_integrate_and_difference_name_mismatched_batches(irb):
    with pytest.raises(ShapeError, match=r"q .* v"):
        rd.integrate(irb, np.zeros((2, 6)), np.zeros((3, 6)), 0.1)
    with pytest.raises(ShapeError, match=r"q0 .* q1"):
        rd.difference(irb, np.zeros((2, 6)), np.zeros((3, 6)))


# -- finding 8: huge quaternions -------------------------------------------------------------
def test_quat_normalize_refuses_huge_quaternions():
    with pytest.raises(NotOnManifoldError, match="norm above"):
        sp.quat_normalize([1e200, 1e200, 0.0, 0.0])
    with pytest.raises(NotOnManifoldError, match="norm above"):
        sp.quat_normalize(np.array([[1.0, 0, 0, 0], [1e200, 1e200, 0.0, 0.0]]))
    np.testing.assert_allclose(sp.quat_normalize([1e100, 1e100, 0.0, 0.0]),
                               [2**-0.5, 2**-0.5, 0.0, 0.0], rtol=1e-15)


def test_integrate_with_huge_base_quaternion(floating):
    q = floating.neutral()
    q[3:7] = (1e200, 1e200, 0.0, 0.0)
    with pytest.raises(NotOnManifoldError):
        rd.integrate(floating, q, np.ones(floating.nv), 0.01)
    q[3:7] = (1e100, 1e100, 0.0, 0.0)  # large but representable: normalized on the way
    xi = rd.integrate(floating, q, np.zeros(floating.nv), 0.01)[3:7]
    np.testing.assert_allclose(xi, [2**-0.5, 2**-0.5, 0.0, 0.0], rtol=1e-15)


# -- finding 9: huge rotation vectors ----------------------------------------------------------
@pytest.mark.parametrize("f, arg", [
    (sp.rotvec_to_rotmat, [1e200, 0.0, 0.0]),
    (sp.rotvec_to_quat, [0.0, 1e200, 0.0]),
    (sp.quat_exp, [1e300, 1e300, 0.0]),
    (sp.se3_exp, [0.0, 0.0, 0.0, 1e200, 0.0, 0.0]),
    (sp.rotvec_to_rotmat, [[0.1, 0.0, 0.0], [1e200, 0.0, 0.0]]),
    (sp.se3_exp, [[0.0] * 6, [0.0, 0.0, 0.0, 1e200, 0.0, 0.0]]),
])
def test_huge_rotation_vectors_are_refused(f, arg):
    with pytest.raises(InputError, match="above"):
        f(arg)


def test_large_but_resolvable_angle_still_works():
    C = sp.rotvec_to_rotmat([0.0, 0.0, 2 * np.pi * 1000 + 0.3])
    np.testing.assert_allclose(C, sp.rotz(0.3), atol=1e-9)


def test_integrate_floating_with_huge_velocity(floating):
    with pytest.raises(InputError):
        rd.integrate(floating, floating.neutral(), np.full(floating.nv, 1e300), 1.0)


# -- finding 10: transform_inverse checks its argument --------------------------------------------
@pytest.mark.parametrize("T", [np.zeros((4, 4)), np.diag([2.0, 2.0, 2.0, 1.0]),
                               np.diag([1.0, 1.0, -1.0, 1.0])])
def test_transform_inverse_refuses_non_rigid(T):
    with pytest.raises(NotOnManifoldError):
        sp.transform_inverse(T)


def test_transform_inverse_refuses_bad_last_row():
    T = np.eye(4)
    T[3, 0] = 0.5
    with pytest.raises(NotOnManifoldError, match="last row"):
        sp.transform_inverse(T)


def test_transform_inverse_check_false_and_rigid():
    T = sp.homogeneous(sp.rotz(0.4), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(sp.transform_inverse(T) @ T, np.eye(4), atol=1e-15)
    S = np.diag([2.0, 2.0, 2.0, 1.0])
    np.testing.assert_array_equal(sp.transform_inverse(S, check=False)[:3, :3], S[:3, :3])


# -- complex input -------------------------------------------------------------------------------
@pytest.mark.parametrize("call", [
    lambda m: rd.frame_pose(m, np.full(6, 0.1 + 1j), "ee"),
    lambda m: rd.frame_jacobian(m, [0.1j] * 6, "ee"),
    lambda m: rd.mass_matrix(m, np.full(6, 0.1 + 0j)),
    lambda m: rd.rnea(m, np.zeros(6), np.zeros(6) + 1j, np.zeros(6)),
    lambda m: rd.integrate(m, np.zeros(6), np.ones(6) * 1j, 0.1),
    lambda m: sp.rotz(0.3 + 1j),
    lambda m: sp.quat_normalize([1j, 0, 0, 1]),
])
def test_complex_input_is_refused_not_truncated(irb, call):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning: an error instead
        with pytest.raises(InputError, match="complex"):
            call(irb)


def test_text_input_is_refused(irb):
    with pytest.raises(ShapeError, match="numeric"):
        rd.frame_pose(irb, ["0.1"] * 6, "ee")
    with pytest.raises(ShapeError, match="numeric"):
        sp.skew(["1", "2", "3"])


# -- empty batches still validate the other arguments ------------------------------------
def test_empty_batch_checks_the_other_arguments(irb):
    q0 = np.zeros((0, 6))
    with pytest.raises(NonFiniteError, match="v"):
        rd.rnea(irb, q0, np.full(6, np.nan), np.zeros(6))
    with pytest.raises(NonFiniteError, match="a"):
        rd.rnea(irb, q0, np.zeros(6), np.full(6, np.inf))
    with pytest.raises(NonFiniteError, match="tau"):
        rd.aba(irb, q0, np.zeros(6), np.full(6, np.nan))
    with pytest.raises(NonFiniteError, match="v"):
        rd.coriolis_centrifugal(irb, q0, np.full(6, np.nan))
    assert rd.rnea(irb, q0, np.zeros(6), np.zeros(6)).shape == (0, 6)


def test_empty_batch_ik_checks_the_target(irb):
    T = np.eye(4)
    T[:3, :3] *= 2.0  # not a rotation
    with pytest.raises(NotOnManifoldError, match="rotation"):
        rd.inverse_kinematics(irb, "ee", T, q0=np.zeros((0, 6)))
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(NonFiniteError, match="target"):
        rd.inverse_kinematics(irb, "ee", T, q0=np.zeros((0, 6)))
    with pytest.raises(NonFiniteError, match="q0"):
        rd.inverse_kinematics(irb, "ee", np.zeros((0, 4, 4)), q0=np.full(6, np.nan))
    res = rd.inverse_kinematics(irb, "ee", np.eye(4), q0=np.zeros((0, 6)))
    assert res.q.shape == (0, 6)


@pytest.mark.parametrize("scale", [1e200, 1e155])
def test_huge_base_quaternion_refused_by_kinematics_and_dynamics(floating, scale):
    q = floating.neutral()
    q[3:7] = (scale, scale, 0.0, 0.0)
    v = np.zeros(floating.nv)
    calls = [
        lambda q: rd.frame_pose(floating, q, "arm"),
        lambda q: rd.frame_jacobian(floating, q, "arm"),
        lambda q: rd.forward_kinematics(floating, q),
        lambda q: rd.mass_matrix(floating, q),
        lambda q: rd.rnea(floating, q, v, v),
        lambda q: rd.aba(floating, q, v, v),
        lambda q: rd.gravity_forces(floating, q),
        lambda q: rd.coriolis_centrifugal(floating, q, v),
    ]
    for call in calls:
        for qq in (q, q.tolist(), np.stack([floating.neutral(), q])):
            with pytest.raises(NotOnManifoldError, match="quaternion"):
                call(qq)


def test_large_base_quaternion_still_normalized(floating):
    q = floating.neutral()
    q[3:7] = (1e100, 0.0, 0.0, 1e100)  # 90° about z, not unit: the kernels normalize
    q1 = floating.neutral()
    q1[3:7] = (2**-0.5, 0.0, 0.0, 2**-0.5)
    np.testing.assert_allclose(rd.frame_pose(floating, q, "arm"),
                               rd.frame_pose(floating, q1, "arm"), atol=1e-12)
    np.testing.assert_allclose(rd.mass_matrix(floating, q), rd.mass_matrix(floating, q1),
                               atol=1e-12)


def test_nan_base_quaternion_is_still_a_non_finite_error(floating):
    q = floating.neutral()
    q[3] = np.nan
    with pytest.raises(NonFiniteError):
        rd.mass_matrix(floating, q)
    with pytest.raises(NonFiniteError):
        rd.frame_pose(floating, q, "arm")


@pytest.mark.parametrize("call", [
    lambda: sp.quat_multiply(np.ones((2, 4)), np.ones((3, 4))),
    lambda: sp.quat_rotate(np.ones((2, 4)), np.ones((3, 3))),
    lambda: sp.homogeneous(np.broadcast_to(np.eye(3), (2, 3, 3)), np.ones((3, 3))),
    lambda: sp.transform_point(np.broadcast_to(np.eye(4), (2, 4, 4)), np.ones((3, 3))),
    lambda: sp.transform_compose(np.broadcast_to(np.eye(4), (2, 4, 4)),
                                 np.broadcast_to(np.eye(4), (3, 4, 4))),
    lambda: sp.rotation_error(np.broadcast_to(np.eye(3), (2, 3, 3)),
                              np.broadcast_to(np.eye(3), (0, 3, 3))),
    lambda: sp.angle_axis_to_rotmat(np.ones(2), np.ones((3, 3))),
])
def test_mismatched_batches_are_shape_errors(call):
    with pytest.raises(ShapeError, match="broadcast"):
        call()


def test_ik_mismatched_batches(irb):
    with pytest.raises(ShapeError, match="broadcast"):
        rd.inverse_kinematics(irb, "ee", np.broadcast_to(np.eye(4), (2, 4, 4)),
                              q0=np.zeros((3, 6)))


@pytest.mark.parametrize("scale", [1e300, 1e200, 1e160])
def test_huge_velocities_do_not_give_silent_nan(irb, scale):
    z, big = np.zeros(6), np.full(6, scale)
    for call in (lambda: rd.rnea(irb, z, big, z), lambda: rd.aba(irb, z, big, z),
                 lambda: rd.coriolis_centrifugal(irb, z, big),
                 lambda: rd.rnea(irb, np.zeros((2, 6)), big, z),
                 lambda: rd.aba(irb, np.zeros((2, 6)), big, z),
                 lambda: rd.rnea(irb, z, z, np.full(6, 1e308))):
        with pytest.raises(NonFiniteError, match="overflowed"):
            call()
    tau = rd.rnea(irb, z, np.full(6, 1e100), z)  # large but representable
    assert np.isfinite(tau).all()


def test_overflowing_products_are_refused():
    big = np.full(4, 1e200)
    with pytest.raises(NonFiniteError, match="overflowed"):
        sp.quat_multiply(big, big)
    T = np.eye(4)
    T[:3, :3] = 1e200
    with pytest.raises(NonFiniteError, match="overflowed"):
        sp.transform_compose(T, T)
    with pytest.raises(NonFiniteError, match="overflowed"):
        sp.transform_point(T, np.full(3, 1e200))
