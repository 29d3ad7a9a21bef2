"""Where robodyn's compiled kernels are cached, and when a cached kernel is stale.

numba keys a cached function by the directory of its source file and that file's
content alone. For robodyn that is wrong twice over: a kernel that embeds helpers
from other modules (the simulation loops embed the dynamics and kinematics kernels)
stays cached after those helpers change, and the same kernels installed in
``site-packages`` and checked out in ``src/`` compile twice, once per directory.

:class:`KernelCacheLocator` (put first in numba's list of locators when numba's
cache module is imported, see ``_numba_start``) files every robodyn kernel under

    <root>/robodyn-<version>/<subpackage path>/

with ``<root>`` numba's ``NUMBA_CACHE_DIR`` when set, else ``$ROBODYN_CACHE_DIR``,
else the user's cache directory (``$XDG_CACHE_HOME/robodyn`` or
``~/.cache/robodyn``). Its source stamp is a hash of the kernel's own file and of
every robodyn module with compiled code that the file imports, directly or through
other robodyn modules: editing any source a kernel may embed makes it compile anew,
and an installed copy and a checkout of the same sources share one cache.
``ROBODYN_CACHE_LOCATOR=numba`` turns this off (numba's own locators).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
ENABLED = os.environ.get("ROBODYN_CACHE_LOCATOR", "").strip().lower() != "numba"


def _version() -> str:
    from robodyn._version import __version__

    return __version__


def cache_root() -> Path:
    """The directory that holds robodyn's kernel caches (see the module docstring)."""
    from numba.core import config

    if config.CACHE_DIR:
        return Path(config.CACHE_DIR) / "robodyn"
    env = os.environ.get("ROBODYN_CACHE_DIR", "").strip()
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME", "").strip()
    return (Path(xdg) if xdg else Path.home() / ".cache") / "robodyn"


def _module_file(root: Path, parts: list[str]) -> Path | None:
    """The file of module ``robodyn.<parts>`` (a module or a package) under ``root``, or None."""
    base = root.joinpath(*parts)
    for f in (base.with_suffix(".py"), base / "__init__.py"):
        if f.is_file():
            return f
    return None


def _module_level_imports(body: list[ast.stmt]):
    """Import statements run when the module is imported (not in functions or TYPE_CHECKING)."""
    for node in body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        elif isinstance(node, ast.If):
            test = node.test
            name = getattr(test, "id", None) or getattr(test, "attr", None)
            if name != "TYPE_CHECKING":
                yield from _module_level_imports(node.body)
            yield from _module_level_imports(node.orelse)
        elif isinstance(node, ast.Try):
            for block in (node.body, node.orelse, node.finalbody,
                          *(h.body for h in node.handlers)):
                yield from _module_level_imports(block)
        elif isinstance(node, ast.With):
            yield from _module_level_imports(node.body)


@functools.cache
def _imports(path: Path, mtime_ns: int, size: int,
             root: Path = PACKAGE_DIR) -> tuple[tuple[bytes, bool], list[Path]]:
    """(content hash, whether the file holds compiled code) and the robodyn files it imports.

    ``from pkg import name`` follows the submodule ``pkg.name`` when there is one, else
    ``pkg`` itself (a re-export); compiled code can only embed what module-level imports
    bring in, so imports inside functions are not followed.
    """
    data = path.read_bytes()
    has_numba = b"numba" in data
    pkg = list(path.relative_to(root).parent.parts)
    found: list[Path] = []
    try:
        body = ast.parse(data).body
    except SyntaxError:
        body = []
    for node in _module_level_imports(body):
        if isinstance(node, ast.Import):
            for a in node.names:
                head = a.name.split(".")
                f = _module_file(root, head[1:]) if head[0] == "robodyn" else None
                if f is not None:
                    found.append(f)
            continue
        mod = node.module.split(".") if node.module else []
        if node.level:
            if node.level - 1 > len(pkg):
                continue
            base = pkg[: len(pkg) - (node.level - 1)] + mod
        elif mod and mod[0] == "robodyn":
            base = mod[1:]
        else:
            continue
        reexport = False
        for a in node.names:
            sub = _module_file(root, [*base, a.name])
            if sub is not None:
                found.append(sub)
            else:
                reexport = True
        f = _module_file(root, base) if reexport else None
        if f is not None:
            found.append(f)
    return (hashlib.sha256(data).digest(), has_numba), found


def _closure_stamp(path: Path, mtime_ns: int, size: int, root: Path) -> str:
    seen: set[Path] = set()
    todo = [path]
    digest = hashlib.sha256(_version().encode())
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        st = f.stat()
        (h, compiled), deps = _imports(f, st.st_mtime_ns, st.st_size, root)
        todo.extend(deps)
    for f in sorted(seen):
        st = f.stat()
        (h, compiled), _ = _imports(f, st.st_mtime_ns, st.st_size, root)
        if compiled or f == path:
            digest.update(str(f.relative_to(root)).encode())
            digest.update(h)
    return digest.hexdigest()


def source_stamp(path: str | os.PathLike, root: str | os.PathLike = PACKAGE_DIR) -> str:
    """Hash of ``path`` and of every compiled robodyn module it imports (transitively);
    ``root`` is the ``robodyn`` package directory that holds ``path``."""
    p = Path(path).resolve()
    st = p.stat()
    return _closure_stamp(p, st.st_mtime_ns, st.st_size, Path(root).resolve())


class _LazyStamp:
    """A source stamp computed when numba first compares or saves it (not at import).

    numba takes the stamp when a kernel is defined, but uses it only when the kernel is
    first compiled or loaded; hashing the import closure then keeps ``import robodyn``
    fast. It compares equal to the plain string and pickles as one.
    """

    __slots__ = ("_path", "_root", "_value")

    def __init__(self, path: Path, root: Path):
        self._path, self._root, self._value = path, root, None

    @property
    def value(self) -> str:
        if self._value is None:
            self._value = source_stamp(self._path, self._root)
        return self._value

    def __eq__(self, other) -> bool:
        other = other.value if isinstance(other, _LazyStamp) else other
        return self.value == other

    def __ne__(self, other) -> bool:
        return not self == other

    def __hash__(self) -> int:
        return hash(self.value)

    def __reduce__(self):
        return (str, (self.value,))


def make_locator(base):
    """The locator class, derived from numba's ``_CacheLocator`` (given: numba imports lazily)."""

    class KernelCacheLocator(base):
        """numba cache locator for robodyn's own kernels (see ``robodyn._numba_cache``)."""

        def __init__(self, py_func, py_file: Path):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            rel = py_file.relative_to(PACKAGE_DIR).parent
            self._cache_path = str(cache_root() / f"robodyn-{_version()}" / rel)

        def get_cache_path(self) -> str:
            return self._cache_path

        def get_source_stamp(self) -> _LazyStamp:
            return _LazyStamp(self._py_file, PACKAGE_DIR)

        def get_disambiguator(self) -> str:
            return str(self._lineno)

        @classmethod
        def from_function(cls, py_func, py_file):
            if not ENABLED:
                return None
            try:
                p = Path(py_file).resolve()
                p.relative_to(PACKAGE_DIR)
            except (ValueError, OSError, TypeError):
                return None  # not one of robodyn's files: numba's own locators
            if not p.is_file():
                return None
            self = cls(py_func, p)
            try:
                self.ensure_cache_path()
            except OSError:
                return None  # unwritable: numba falls back to its own locators
            return self

    return KernelCacheLocator


def install(caching) -> bool:
    """Put robodyn's locator first in ``caching.CacheImpl._locator_classes``."""
    impl = getattr(caching, "CacheImpl", None)
    base = getattr(caching, "_CacheLocator", None)
    classes = getattr(impl, "_locator_classes", None)
    if not (ENABLED and isinstance(classes, list) and base is not None):
        return False
    if any(getattr(c, "__name__", "") == "KernelCacheLocator" for c in classes):
        return False
    classes.insert(0, make_locator(base))
    return True
