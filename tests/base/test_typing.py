"""The typed public surface (issue 21, finding 9): every public function and method of the
subpackages annotated (parameters and return), the lazily served top-level names visible to
type checkers (a typo in ``rd.<name>`` is an error, not Any), and mypy seeing ndarray results
in a user's script."""

from __future__ import annotations

import ast
import enum
import importlib
import importlib.util
import inspect
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import robodyn

SRC = Path(robodyn.__file__).resolve().parent
ROOT = SRC.parent.parent
SUBPACKAGES = ("spatial", "model", "kinematics", "dynamics", "control", "sim", "rotorcraft",
               "fixedwing", "viz")

# qualified name -> why it may stay unannotated (none today; keep each entry justified)
EXEMPT: dict[str, str] = {}


def _missing(fn) -> list[str]:
    """The parameters (and "return") of ``fn`` without an annotation."""
    sig = inspect.signature(fn)
    out = [p.name for i, p in enumerate(sig.parameters.values())
           if p.annotation is inspect.Parameter.empty
           and not (i == 0 and p.name in ("self", "cls"))]
    if sig.return_annotation is inspect.Signature.empty:
        out.append("return")
    return out


def _ours(obj) -> bool:
    return getattr(obj, "__module__", "").startswith("robodyn")


def public_functions() -> dict[str, object]:
    """Qualified name -> function, for every public function and method reached from the
    subpackages' public names (numba kernels are dispatchers, not functions: left out)."""
    found: dict[str, object] = {}
    seen: set[int] = set()

    def add(name: str, fn) -> None:
        if inspect.isfunction(fn) and _ours(fn) and id(fn) not in seen:
            seen.add(id(fn))
            found[name] = fn

    for pkg in SUBPACKAGES:
        mod = importlib.import_module(f"robodyn.{pkg}")
        names = getattr(mod, "__all__", None) or [n for n in dir(mod) if not n.startswith("_")]
        for n in names:
            obj = getattr(mod, n)
            qual = f"{pkg}.{n}"
            if inspect.isclass(obj) and _ours(obj) and id(obj) not in seen:
                seen.add(id(obj))
                for attr, val in vars(obj).items():
                    if attr.startswith("_") and attr != "__init__":
                        continue
                    if attr == "__init__" and issubclass(obj, enum.Enum):
                        continue
                    if isinstance(val, staticmethod | classmethod):
                        val = val.__func__
                    if isinstance(val, property):
                        val = val.fget
                    add(f"{qual}.{attr}", val)
            else:
                add(qual, obj)
    return found


def test_every_public_function_is_fully_annotated():
    funcs = public_functions()
    assert len(funcs) > 450  # the walk reached the API (about 520 functions and methods)
    gaps = {name: miss for name, fn in funcs.items()
            if (miss := _missing(fn)) and name not in EXEMPT}
    covered = 1 - len(gaps) / len(funcs)
    listing = "\n".join(f"  {n}: {m}" for n, m in sorted(gaps.items()))
    assert not gaps, f"{covered:.1%} fully annotated; unannotated:\n{listing}"
    assert set(EXEMPT) <= set(funcs), "an exemption names a function that is gone"


def test_lazy_names_are_spelled_out_for_type_checkers():
    """Every name robodyn's ``__getattr__`` serves is imported under ``TYPE_CHECKING``."""
    tree = ast.parse((SRC / "__init__.py").read_text(encoding="utf-8"))
    typed: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            for imp in ast.walk(node):
                if isinstance(imp, ast.ImportFrom):
                    for a in imp.names:
                        assert a.asname == a.name or a.name == "robots", \
                            f"{a.name}: re-export it as 'import {a.name} as {a.name}'"
                        typed.add(a.asname or a.name)
    served = set(robodyn._LAZY_MODULES) | set(robodyn._LAZY_FROM)
    for modname in robodyn._LAZY_ALL_OF:
        served |= set(importlib.import_module(modname).__all__)
    assert served - typed == set()


def test_lazy_behaviour_is_kept():
    code = ("import sys, robodyn as rd; assert 'robodyn.dynamics' not in sys.modules; "
            "rd.rnea; assert 'robodyn.dynamics' in sys.modules")
    env = {**os.environ, "PYTHONPATH": str(SRC.parent)}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)


USER_SCRIPT = """\
import numpy as np
import robodyn as rd

model = rd.models.panda()
q = np.zeros(model.nq)
T = rd.frame_pose(model, q, "ee")
tau = rd.rnea(model, q, q, q)
reveal_type(T)
reveal_type(tau)
reveal_type(rd.mass_matrix(model, [0.0] * 7))
rd.rneaa(model, q, q, q)  # a typo: an error, not Any
"""


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None,
                    reason="mypy is not installed (pip install 'robodyn[test]')")
def test_mypy_sees_ndarray_results_in_a_user_script(tmp_path):
    script = tmp_path / "user.py"
    script.write_text(textwrap.dedent(USER_SCRIPT), encoding="utf-8")
    env = {**os.environ, "MYPYPATH": str(SRC.parent)}
    res = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
         "--cache-dir", str(tmp_path / "cache"), "--no-error-summary", str(script)],
        capture_output=True, text=True, env=env, cwd=ROOT, timeout=600)
    out = res.stdout + res.stderr
    revealed = [ln for ln in out.splitlines() if "Revealed type is" in ln]
    assert len(revealed) == 3, out
    for ln in revealed:
        assert "numpy.ndarray" in ln and "numpy.float64" in ln, ln
    errors = [ln for ln in out.splitlines() if ": error:" in ln]
    assert len(errors) == 1 and 'has no attribute "rneaa"' in errors[0], out
    assert "user.py:11:" in errors[0], out  # rd.rnea, rd.frame_pose, rd.models are known


SRC_DIR = os.path.dirname(os.path.dirname(os.path.abspath(importlib.util.find_spec(
    "robodyn").origin)))


def test_private_names_do_not_import_the_heavy_layers():
    """`from robodyn import _submodule` asks the lazy __getattr__ first; it must say no
    without importing kinematics, dynamics and control."""
    code = ("import sys, robodyn\n"
            "assert not hasattr(robodyn, '_no_such_thing')\n"
            "from robodyn import _numba_cache\n"
            "print(sorted(m for m in ('robodyn.kinematics', 'robodyn.dynamics', "
            "'robodyn.control') if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, env={**os.environ, "PYTHONPATH": SRC_DIR})
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.strip() == "[]"
