"""robodyn._numba_start: cached kernels load without numba's compiler start-up, and give
the same results as numba's own loading path (checked in fresh interpreters)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

pytest.importorskip("numba")

# Kernels of several layers: kinematics (single and SoA batch), dynamics, and a kernel that
# calls LAPACK and BLAS from compiled code (the HQP's refinement: np.linalg.solve, @).
WORK = textwrap.dedent("""
    import json, sys
    import numpy as np
    import robodyn as rd
    from robodyn.control.wbc import _hqp_kernels
    m = rd.models.panda()
    rng = np.random.default_rng(3)
    q = m.random_configuration(rng)
    Q = m.random_configuration(rng, size=70)
    v = rng.standard_normal(m.nv)
    out = {}
    out["jac"] = rd.frame_jacobian(m, q, "ee").tolist()
    out["arraymath_after_first_call"] = "numba.np.arraymath" in sys.modules
    out["pose_batch"] = rd.frame_pose(m, Q, "ee").tolist()
    out["M"] = rd.mass_matrix(m, q).tolist()
    out["aba"] = rd.aba(m, q, v, np.ones(m.nv)).tolist()
    A = rng.standard_normal((4, 3))
    G = np.eye(3)
    z, ok = _hqp_kernels.refine(A, rng.standard_normal(4), np.full(3, 0.5), G, np.full(3, 0.5),
                                1e-9)
    out["refine"] = [z.tolist(), int(ok)]
    print(json.dumps(out))
""")


def _run(env_extra: dict[str, str]) -> dict:
    env = {**os.environ, **env_extra}
    res = subprocess.run([sys.executable, "-c", WORK], capture_output=True, text=True, env=env,
                         timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_fast_loads_match_numbas_own_path():
    warm = _run({})  # compiles whatever is not cached yet, fills the cache
    fast = _run({})  # every kernel now loads from the cache through the hook
    full = _run({"ROBODYN_NUMBA_FULL_INIT": "1"})
    # the hook really skipped the registry refresh: numba's lowering registries (arraymath)
    # are not imported by a cached load, while numba's own path imports them
    assert fast["arraymath_after_first_call"] is False
    assert full["arraymath_after_first_call"] is True
    for key in ("jac", "pose_batch", "M", "aba"):
        np.testing.assert_array_equal(np.array(fast[key]), np.array(full[key]), err_msg=key)
        np.testing.assert_array_equal(np.array(warm[key]), np.array(full[key]), err_msg=key)
    assert fast["refine"] == full["refine"]


def test_cache_miss_still_compiles(tmp_path):
    """With an empty cache directory the hook's load misses and numba compiles as usual."""
    code = textwrap.dedent("""
        import sys
        import numpy as np
        import robodyn
        from robodyn.kinematics import _core
        x = np.linspace(-4.0, 4.0, 9)
        s, c = np.empty(9), np.empty(9)
        _core.sincos_array(x, s, c)
        import numba
        @numba.njit
        def norm(a):
            return np.sqrt(np.dot(a, a))
        print(float(np.abs(s - np.sin(x)).max()), float(np.abs(c - np.cos(x)).max()),
              norm(np.array([3.0, 4.0])))
    """)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    ds, dc, n = map(float, res.stdout.split())
    assert ds < 1e-15 and dc < 1e-15
    assert n == 5.0


def test_patch_is_idempotent_and_scoped():
    import numba.core.caching as caching

    from robodyn import _numba_start

    assert _numba_start.patch(caching) is False  # installed once, by import robodyn
    assert getattr(caching.Cache.load_overload, "_robodyn", False) is True

    class Fake:
        _py_func = np.sum  # a foreign function: numba's own path

    assert _numba_start._ours(Fake()) is False
    Fake._py_func = _numba_start.patch
    assert _numba_start._ours(Fake()) is True
