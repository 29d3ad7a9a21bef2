"""robodyn's kernel cache: one cache for an installed copy and a checkout; stamps that see
every compiled module a kernel imports."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import robodyn
from robodyn import _numba_cache

# a small kernel (cheap to compile) and the dispatcher's own hit/miss counters
_PROBE = textwrap.dedent("""
    import numpy as np
    import robodyn
    from robodyn.kinematics import _core
    x = np.linspace(-4.0, 4.0, 9)
    s, c = np.empty(9), np.empty(9)
    _core.sincos_array(x, s, c)
    st = _core.sincos_array.stats
    print(robodyn.__file__, sum(st.cache_hits.values()), sum(st.cache_misses.values()),
          float(np.abs(s - np.sin(x)).max()))
""")


def _copy_package(dst: Path) -> Path:
    src = Path(robodyn.__file__).parent
    shutil.copytree(src, dst / "robodyn", ignore=shutil.ignore_patterns("__pycache__"))
    return dst


def _probe(path: Path, cache: Path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(path)}
    res = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         env=env, timeout=600, cwd=path)
    assert res.returncode == 0, res.stderr[-3000:]
    file, hits, misses, err = res.stdout.split()
    assert float(err) < 1e-15
    assert Path(file).resolve().is_relative_to(path.resolve())
    return int(hits), int(misses)


def test_two_copies_of_the_sources_share_one_cache(tmp_path):
    a = _copy_package(tmp_path / "site")
    b = _copy_package(tmp_path / "checkout")
    cache = tmp_path / "cache"
    assert _probe(a, cache) == (0, 1)          # compiled once ...
    assert _probe(b, cache) == (1, 0)          # ... and loaded by the other copy
    kept = list((cache / "robodyn").rglob("*.nbi"))
    assert kept and all(f"robodyn-{robodyn.__version__}" in str(f) for f in kept)


def test_editing_an_embedded_module_recompiles_what_embeds_it(tmp_path):
    a = _copy_package(tmp_path / "pkg")
    cache = tmp_path / "cache"
    assert _probe(a, cache) == (0, 1)
    assert _probe(a, cache) == (1, 0)
    # kinematics/_core.py is the probe's own file; a module it does not import changes nothing
    with open(a / "robodyn" / "rotorcraft" / "_kernels.py", "a") as f:
        f.write("\n# an edit\n")
    assert _probe(a, cache) == (1, 0)
    # the stamp of a kernel of dynamics/_aba.py covers kinematics/_core.py, which it imports
    root = a / "robodyn"
    before = _numba_cache.source_stamp(root / "dynamics" / "_aba.py", root)
    with open(a / "robodyn" / "kinematics" / "_core.py", "a") as f:
        f.write("\n# an edit\n")
    assert _numba_cache.source_stamp(root / "dynamics" / "_aba.py", root) != before
    assert _probe(a, cache) == (0, 1)


def test_stamps_follow_module_level_robodyn_imports_only():
    pkg = _numba_cache.PACKAGE_DIR
    st = (pkg / "sim" / "_compiled_hard.py").stat()
    _, deps = _numba_cache._imports((pkg / "sim" / "_compiled_hard.py").resolve(),
                                    st.st_mtime_ns, st.st_size)
    names = {str(p.relative_to(pkg)) for p in deps}
    assert "sim/_compiled_contacts.py" in names
    assert all(not n.startswith("numpy") for n in names)
    st = (pkg / "kinematics" / "_core.py").stat()
    _, deps = _numba_cache._imports((pkg / "kinematics" / "_core.py").resolve(),
                                    st.st_mtime_ns, st.st_size)
    assert not any("dynamics" in str(p) for p in deps)


def test_locator_is_installed_once_and_leaves_foreign_functions_to_numba():
    import numba.core.caching as caching
    import numpy as np

    names = [c.__name__ for c in caching.CacheImpl._locator_classes]
    assert names.count("KernelCacheLocator") == 1 and names[0] == "KernelCacheLocator"
    assert _numba_cache.install(caching) is False
    loc = caching.CacheImpl._locator_classes[0]
    assert loc.from_function(np.sum, np.__file__) is None


def test_lazy_stamp_compares_and_pickles_as_the_plain_hash():
    import pickle

    path = _numba_cache.PACKAGE_DIR / "dynamics" / "_aba.py"
    lazy = _numba_cache._LazyStamp(path, _numba_cache.PACKAGE_DIR)
    plain = _numba_cache.source_stamp(path)
    back = pickle.loads(pickle.dumps(lazy))
    assert type(back) is str and back == plain
    assert plain == lazy and not (plain != lazy) and lazy != plain + "x"
