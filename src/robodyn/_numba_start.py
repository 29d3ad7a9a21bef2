"""Faster start-up of robodyn's compiled kernels from numba's on-disk cache.

Loading a cached kernel costs numba ≈ 0.3–0.5 s the first time in a process,
almost all of it spent making the compiler ready: ``load_overload`` first calls
``target_context.refresh()``, which imports and installs every lowering and
typing registry (and ``scipy.linalg``, which ``numba.np.arraymath`` imports to
detect BLAS). None of that is needed to link object code that was already
compiled; only the runtime (NRT) must be initialized. For robodyn's own
kernels this module makes a cache load do just that, so the first kinematics
call of a process costs ≈ 50–80 ms instead of ≈ 0.4 s. A real compilation
(a cache miss, or any other numba function) still refreshes the contexts in
full, as numba's compiler does before every compilation.

The hook is installed by ``import robodyn`` without importing numba: if numba
is not imported yet, a one-shot import hook patches ``numba.core.caching`` when
it is. ``ROBODYN_NUMBA_FULL_INIT=1`` turns it off (numba's own path).
"""

from __future__ import annotations

import importlib.abc
import os
import sys

_MODULE = "numba.core.caching"
ENABLED = os.environ.get("ROBODYN_NUMBA_FULL_INIT", "").strip() not in ("1", "true", "yes")


def _ours(cache) -> bool:
    mod = getattr(getattr(cache, "_py_func", None), "__module__", None) or ""
    return mod.startswith("robodyn.")


def patch(caching) -> bool:
    """Make ``caching.Cache.load_overload`` skip the context refresh for robodyn kernels."""
    cls = getattr(caching, "Cache", None)
    orig = getattr(cls, "load_overload", None)
    if orig is None or getattr(orig, "_robodyn", False):
        return False
    if not (hasattr(cls, "_load_overload") and hasattr(cls, "_guard_against_spurious_io_errors")):
        return False  # numba's internals changed: keep its own path

    def load_overload(self, sig, target_context):
        if not (ENABLED and _ours(self)):
            return orig(self, sig, target_context)
        from numba.core.runtime import rtsys

        rtsys.initialize(target_context)  # what loading needs of the refresh
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)
        return None  # the guard swallowed an I/O error: numba compiles instead

    load_overload._robodyn = True
    load_overload.__doc__ = orig.__doc__
    cls.load_overload = load_overload
    return True


class _PatchOnImport(importlib.abc.MetaPathFinder):
    """One-shot finder: lets the real finder load ``numba.core.caching``, then patches it."""

    def find_spec(self, name, path, target=None):
        if name != _MODULE:
            return None
        try:
            sys.meta_path.remove(self)
        except ValueError:  # pragma: no cover
            pass
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            spec = find(name, path, target) if find is not None else None
            if spec is not None:
                break
        else:  # pragma: no cover
            return None
        loader = spec.loader
        run = getattr(loader, "exec_module", None)
        if run is None:  # pragma: no cover
            return spec

        def exec_module(module):
            run(module)
            _patch_all(module)

        loader.exec_module = exec_module
        return spec


def _patch_all(caching) -> None:
    """The fast cache load (unless turned off) and robodyn's cache locator."""
    from robodyn import _numba_cache

    for step in (patch if ENABLED else None, _numba_cache.install):
        try:
            if step is not None:
                step(caching)
        except Exception:  # pragma: no cover - never break importing numba
            pass


def install() -> None:
    """Patch now if numba's cache module is imported, else when it is.

    Besides the fast load, robodyn's kernels get their own cache locator
    (``robodyn._numba_cache``: one cache for an installed copy and a checkout, stamps
    that cover every source a kernel embeds).
    """
    mod = sys.modules.get(_MODULE)
    if mod is not None:
        _patch_all(mod)
    elif not any(isinstance(f, _PatchOnImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _PatchOnImport())
