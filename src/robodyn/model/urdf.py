"""URDF loader: a safely parsed URDF file (or string) as a :class:`~robodyn.model.Model`.

Links become bodies (a link's frame is its parent joint's frame, as in the
URDF spec), joints become joints, ``<inertial>`` becomes the body inertia
(rotated from the inertial origin into the link frame), and ``<visual>``
elements are kept, with resolved mesh paths, in ``Model.visuals``.

Parsing goes through :mod:`defusedxml` with DTDs, entity declarations and
external references all forbidden, and inputs above :data:`MAX_BYTES` are
refused, so a hostile file fails fast with :class:`ModelFileError`.

>>> from robodyn.model.urdf import load_urdf
>>> m = load_urdf('''<robot name="r">
...   <link name="base"/>
...   <link name="arm"><inertial><mass value="1"/>
...     <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
...   <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
...     <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
...     <limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
... </robot>''')
>>> m.nq, m.joint_names, m.upper.tolist()
(1, ('j1',), [1.0])
"""

from __future__ import annotations

import math
import os
import warnings
from collections import deque
from collections.abc import Mapping, Sequence
from pathlib import Path
from xml.etree.ElementTree import Element, ParseError

import numpy as np

from robodyn.errors import InputError, ModelError, ModelFileError, ModelWarning
from robodyn.model.builder import ModelBuilder
from robodyn.model.inertia import Inertia
from robodyn.model.joint import Joint, JointType
from robodyn.model.model import Model
from robodyn.spatial import euler_to_rotmat

__all__ = ["MAX_BYTES", "load_urdf", "resolve_mesh_path", "rpy_to_rotmat"]

MAX_BYTES = 50 * 1024 * 1024  # refuse model files larger than this

PackageDirs = Sequence[str | os.PathLike] | Mapping[str, str | os.PathLike] | str | os.PathLike


def rpy_to_rotmat(rpy) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: C = Rz(yaw) Ry(pitch) Rx(roll).

    >>> np.round(rpy_to_rotmat((0.0, 0.0, np.pi / 2)) @ [1.0, 0.0, 0.0], 12).tolist()
    [0.0, 1.0, 0.0]
    """
    r, p, y = (float(a) for a in rpy)
    return euler_to_rotmat((y, p, r), "zyx")


# -- safe XML ---------------------------------------------------------------------------------

def read_model_text(source: str | bytes | os.PathLike[str],
                    what: str = "model") -> tuple[bytes, Path | None]:
    """Bytes of a model file or string, and its path (None for a string); size-bounded."""
    if isinstance(source, bytes | bytearray):
        data, path = bytes(source), None
    elif isinstance(source, str) and source.lstrip().startswith("<"):
        data, path = source.encode("utf-8"), None
    elif isinstance(source, str | os.PathLike):
        path = Path(source)
        if not path.is_file():
            raise ModelFileError(f"{what} file not found: {str(path)!r}")
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise ModelFileError(f"{what} file {str(path)!r} is {size} bytes; refusing files "
                                 f"over {MAX_BYTES} bytes")
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise ModelFileError(f"cannot read {what} file {str(path)!r}: {exc}") from exc
    else:
        raise InputError(f"{what} source must be a path or an XML string, got "
                         f"{type(source).__name__}")
    if len(data) > MAX_BYTES:
        raise ModelFileError(f"{what} text is {len(data)} bytes; refusing over {MAX_BYTES}")
    return data, path


def parse_xml(data: bytes, what: str = "model") -> Element:
    """Parse XML with DTDs, entities and external references forbidden."""
    import defusedxml
    import defusedxml.ElementTree as DET

    try:
        return DET.fromstring(data, forbid_dtd=True, forbid_entities=True, forbid_external=True)
    except defusedxml.DTDForbidden as exc:
        raise ModelFileError(f"{what}: DTDs (<!DOCTYPE ...>) are not allowed: {exc}") from None
    except defusedxml.EntitiesForbidden as exc:
        raise ModelFileError(f"{what}: XML entity declarations are not allowed: {exc}") from None
    except defusedxml.DefusedXmlException as exc:
        raise ModelFileError(f"{what}: unsafe XML rejected: {exc}") from None
    except ParseError as exc:
        raise ModelFileError(f"{what}: malformed XML: {exc}") from None


# -- attribute helpers ------------------------------------------------------------------------

def _floats(el: Element | None, attr: str, n: int, default, where: str,
            allow_inf: bool = False) -> np.ndarray:
    if el is None or el.get(attr) is None:
        return np.array(default, dtype=float)
    text = el.get(attr, "")
    try:
        vals = [float(t) for t in text.replace(",", " ").split()]
    except ValueError:
        raise ModelFileError(f"{where}: <{el.tag} {attr}={text!r}> is not a list of {n} "
                             f"numbers") from None
    if len(vals) != n:
        raise ModelFileError(f"{where}: <{el.tag} {attr}={text!r}> needs {n} numbers, "
                             f"got {len(vals)}")
    a = np.array(vals)
    if np.isnan(a).any() or (not allow_inf and not np.isfinite(a).all()):
        raise ModelFileError(f"{where}: <{el.tag} {attr}={text!r}> must be finite")
    return a


def _float(el: Element | None, attr: str, default: float, where: str,
           allow_inf: bool = False) -> float:
    return float(_floats(el, attr, 1, [default], where, allow_inf)[0])


def _tuple(a) -> tuple[float, ...]:
    return tuple(float(x) for x in a)


def _origin(parent: Element, where: str) -> np.ndarray:
    o = parent.find("origin")
    T = np.eye(4)
    T[:3, :3] = rpy_to_rotmat(_floats(o, "rpy", 3, (0.0, 0.0, 0.0), where))
    T[:3, 3] = _floats(o, "xyz", 3, (0.0, 0.0, 0.0), where)
    return T


def _name(el: Element, what: str) -> str:
    n = el.get("name")
    if not n:
        raise ModelFileError(f"a <{el.tag}> has no name attribute ({what})")
    return n


# -- package paths ----------------------------------------------------------------------------

def _package_map(package_dirs: PackageDirs | None) -> tuple[dict[str, Path], list[Path]]:
    if package_dirs is None:
        return {}, []
    if isinstance(package_dirs, str | os.PathLike):
        package_dirs = [package_dirs]
    if isinstance(package_dirs, Mapping):
        return {str(k): Path(v) for k, v in package_dirs.items()}, []
    return {}, [Path(p) for p in package_dirs]


def resolve_mesh_path(uri: str, base_dir: str | os.PathLike | None = None,
                      package_dirs: PackageDirs | None = None) -> str | None:
    """Resolve a URDF mesh ``filename`` to an absolute path, or None if it cannot be located.

    ``package://pkg/rest`` is looked up in ``package_dirs``: a mapping
    package name → package folder, or folders that *contain* package folders.
    Relative paths are taken relative to ``base_dir`` (the URDF's folder);
    ``file://`` URIs and absolute paths are kept. A package path that leaves
    its package folder (``..``) raises :class:`ModelFileError`.

    >>> resolve_mesh_path("package://robot/meshes/a.stl", package_dirs={"robot": "/opt/robot"})
    '/opt/robot/meshes/a.stl'
    >>> resolve_mesh_path("package://robot/../../etc/passwd", package_dirs={"robot": "/opt/r"})
    Traceback (most recent call last):
    ...
    robodyn.errors.ModelFileError: mesh path 'package://robot/../../etc/passwd' escapes its ...
    """
    if uri.startswith("package://"):
        pkg, _, rest = uri[len("package://"):].partition("/")
        if not pkg:
            raise ModelFileError(f"mesh path {uri!r} names no package")
        named, roots = _package_map(package_dirs)
        root = named.get(pkg)
        if root is None:
            for r in roots:
                if (r / pkg).is_dir():
                    root = r / pkg
                    break
        if root is None:
            if ".." in Path(rest).parts:
                raise ModelFileError(f"mesh path {uri!r} escapes its package folder")
            return None
        root = Path(os.path.abspath(root))
        full = Path(os.path.normpath(root / rest))
        if os.path.commonpath([str(root), str(full)]) != str(root) or ".." in Path(rest).parts:
            raise ModelFileError(f"mesh path {uri!r} escapes its package folder")
        return str(full)
    if uri.startswith("file://"):
        return os.path.normpath(uri[len("file://"):])
    if "://" in uri:
        raise ModelFileError(f"mesh path {uri!r}: unsupported URI scheme")
    p = Path(uri)
    if p.is_absolute():
        return os.path.normpath(p)
    if base_dir is None:
        return None
    return os.path.normpath(Path(os.path.abspath(base_dir)) / p)


# -- the loader -------------------------------------------------------------------------------

_SUPPORTED = ("revolute", "continuous", "prismatic", "fixed", "floating")


def _inertial(link: Element, where: str) -> Inertia:
    el = link.find("inertial")
    if el is None:
        return Inertia.zero()
    mass_el = el.find("mass")
    m = _float(mass_el, "value", 0.0, where)
    if m < 0:
        raise ModelFileError(f"{where}: negative mass {m}")
    I_el = el.find("inertia")
    vals = {k: _float(I_el, k, 0.0, where) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    I = np.array([[vals["ixx"], vals["ixy"], vals["ixz"]],
                  [vals["ixy"], vals["iyy"], vals["iyz"]],
                  [vals["ixz"], vals["iyz"], vals["izz"]]])
    T = _origin(el, where)
    C = T[:3, :3]
    try:
        return Inertia(m, T[:3, 3], C @ I @ C.T)
    except ModelError as exc:
        raise ModelFileError(f"{where}: {exc}") from None


def _check_acyclic(links, parent_of: Mapping[str, tuple]) -> None:
    """ModelFileError if walking up the parents from some link comes back to it.

    Each walk stops at a link already known to reach the root, so every link is visited
    once: linear in the number of links (walking every link up to the root was quadratic).
    """
    reaches_root: set[str] = set()
    for n in links:
        path = []
        on_path = set()
        cur = n
        while cur in parent_of and cur not in reaches_root:
            if cur in on_path:
                raise ModelFileError(f"URDF: the joints form a cycle through link {cur!r}")
            path.append(cur)
            on_path.add(cur)
            cur = parent_of[cur][0]
        reaches_root.update(path)


def _check_triangle(inertias: dict[str, Inertia], strict: bool) -> None:
    """Warn about (or with ``strict`` refuse) link inertias that violate the triangle
    inequality I₁ + I₂ ≥ I₃ of the principal moments."""
    bad = []
    for n, inertia in inertias.items():
        if inertia.mass > 0.0 and not inertia.is_physical():
            e = inertia.principal_moments()
            bad.append(f"{n!r} (principal moments {np.array2string(e, precision=3)})")
    if not bad:
        return
    msg = (f"URDF: the inertia of link{'s' if len(bad) > 1 else ''} {', '.join(bad)} "
           "violates the triangle inequality I1 + I2 >= I3 (physically impossible)")
    if strict:
        raise ModelFileError(msg)
    warnings.warn(msg + "; loaded anyway (strict=True refuses it)", ModelWarning, stacklevel=3)


def _visuals(link: Element, where: str, materials: dict, base_dir, package_dirs) -> list:
    out = []
    for vis in link.findall("visual"):
        T = _origin(vis, where)
        g = vis.find("geometry")
        if g is None or len(g) == 0:
            continue
        shape = g[0]
        geom: dict = {"type": shape.tag}
        if shape.tag == "mesh":
            uri = shape.get("filename", "")
            geom["uri"] = uri
            geom["filename"] = resolve_mesh_path(uri, base_dir, package_dirs) if uri else None
            geom["scale"] = _tuple(_floats(shape, "scale", 3, (1.0, 1.0, 1.0), where))
        elif shape.tag == "box":
            geom["size"] = _tuple(_floats(shape, "size", 3, (0.0, 0.0, 0.0), where))
        elif shape.tag in ("cylinder", "capsule"):
            geom["radius"] = _float(shape, "radius", 0.0, where)
            geom["length"] = _float(shape, "length", 0.0, where)
        elif shape.tag == "sphere":
            geom["radius"] = _float(shape, "radius", 0.0, where)
        else:
            continue
        mat = vis.find("material")
        rgba = None
        if mat is not None:
            col = mat.find("color")
            if col is not None:
                rgba = _tuple(_floats(col, "rgba", 4, (0.5, 0.5, 0.5, 1.0), where))
            elif mat.get("name") in materials:
                rgba = materials[mat.get("name")]
        geom["rgba"] = rgba
        out.append((T, geom))
    return out


def load_urdf(source: str | bytes | os.PathLike[str], floating_base: bool = False,
              merge_fixed: bool = True,
              package_dirs: PackageDirs | None = None, *,
              base_dir: str | os.PathLike[str] | None = None,
              mimic: str = "error", lock_joints: Sequence[str] = (),
              name: str | None = None, strict: bool = False) -> Model:
    """Load a URDF file or XML string as a :class:`Model`.

    ``floating_base``: the root link gets a free joint (q = (r, ξ(w,x,y,z), q_j)).
    ``merge_fixed``: links on fixed joints are merged into their parent and kept
    as frames. ``package_dirs``: where ``package://`` mesh paths are resolved
    (see :func:`resolve_mesh_path`); ``base_dir`` is the folder relative mesh
    paths are taken from (default: the file's folder). ``mimic``: ``"error"``
    rejects mimic joints, ``"independent"`` loads them as ordinary joints with
    their own coordinate. ``lock_joints``: names of joints loaded as fixed at
    q = 0 (e.g. a gripper's fingers). A root link named ``world`` is taken as the world
    itself. A ``floating`` joint is allowed only from the world to the root.
    Raises :class:`ModelFileError` for unsafe, malformed or inconsistent files
    (negative or non-finite masses, inertias that are not positive semi-definite,
    negative velocity or effort limits). A link inertia whose principal moments violate
    the triangle inequality (physically impossible, but found in real robot files, e.g.
    ANYmal C's cameras) gives a :class:`~robodyn.errors.ModelWarning` naming the links;
    ``strict=True`` refuses it instead.
    """
    if mimic not in ("error", "independent"):
        raise InputError(f"mimic must be 'error' or 'independent', got {mimic!r}")
    data, path = read_model_text(source, "URDF")
    root = parse_xml(data, "URDF")
    if root.tag != "robot":
        raise ModelFileError(f"URDF: the root element must be <robot>, got <{root.tag}>")
    if base_dir is None and path is not None:
        base_dir = path.parent
    robot_name = name or root.get("name") or (path.stem if path else "robot")

    materials = {}
    for mat in root.findall("material"):
        col = mat.find("color")
        if mat.get("name") and col is not None:
            materials[mat.get("name")] = _tuple(_floats(col, "rgba", 4, (0.5,) * 3 + (1.0,),
                                                       f"material {mat.get('name')!r}"))

    links: dict[str, Element] = {}
    for link in root.findall("link"):
        n = _name(link, "link")
        if n in links:
            raise ModelFileError(f"URDF: duplicate link name {n!r}")
        links[n] = link
    if not links:
        raise ModelFileError("URDF: the robot has no links")

    joints = []
    parent_of: dict[str, tuple[str, Element]] = {}
    seen_joints = set()
    for j in root.findall("joint"):
        jn = _name(j, "joint")
        if jn in seen_joints:
            raise ModelFileError(f"URDF: duplicate joint name {jn!r}")
        seen_joints.add(jn)
        jt = j.get("type")
        if jt not in _SUPPORTED:
            raise ModelFileError(f"URDF joint {jn!r}: unknown or unsupported joint type {jt!r}; "
                                 f"supported: {', '.join(_SUPPORTED)}")
        pe, ce = j.find("parent"), j.find("child")
        p = pe.get("link") if pe is not None else None
        c = ce.get("link") if ce is not None else None
        for role, ln in (("parent", p), ("child", c)):
            if not ln:
                raise ModelFileError(f"URDF joint {jn!r} has no {role} link")
            if ln not in links:
                raise ModelFileError(f"URDF joint {jn!r}: {role} link {ln!r} does not exist")
        if p == c:
            raise ModelFileError(f"URDF joint {jn!r}: link {p!r} is its own parent (cycle)")
        if c in parent_of:
            raise ModelFileError(f"URDF link {c!r} has two parents: joints "
                                 f"{parent_of[c][1].get('name')!r} and {jn!r}")
        if j.find("mimic") is not None and mimic == "error" and jn not in set(lock_joints):
            raise ModelFileError(f"URDF joint {jn!r}: mimic joints are not supported "
                                 f"(load with mimic='independent' to treat them as "
                                 f"independent joints)")
        parent_of[c] = (p, j)
        joints.append(j)

    lock = set(lock_joints)
    missing = lock - seen_joints
    if missing:
        raise ModelFileError(f"URDF: lock_joints names unknown joints {sorted(missing)}")
    for j in joints:
        if j.get("name") in lock and j.get("type") != "floating":
            j.set("type", "fixed")
    roots = [n for n in links if n not in parent_of]
    if not roots:
        raise ModelFileError("URDF: every link has a parent; the joints form a cycle")
    if len(roots) > 1:
        raise ModelFileError(f"URDF: the links do not form one tree; roots: {roots}")
    _check_acyclic(links, parent_of)

    root_link = roots[0]
    world_is_root = root_link == "world"
    b = ModelBuilder(robot_name)
    inertias = {}
    for n, link in links.items():
        inertias[n] = _inertial(link, f"URDF link {n!r}")
    _check_triangle(inertias, strict)

    if world_is_root:
        b.add_frame("world", None)
    else:
        rj = "root_joint" if "root_joint" not in seen_joints else f"{root_link}_root_joint"
        b.add_body(root_link, None, Joint(rj, JointType.FIXED), inertia=inertias[root_link])

    # joints in a parent-before-child order (the builder sorts too; keep file order otherwise)
    children: dict[str, list[Element]] = {}
    for j in joints:
        children.setdefault(parent_of[j.find("child").get("link")][0], []).append(j)
    stack = deque([root_link])
    while stack:
        pl = stack.popleft()
        for j in children.get(pl, []):
            _add_joint(b, j, None if (world_is_root and pl == "world") else pl, inertias)
            stack.append(j.find("child").get("link"))

    try:
        model = b.build(floating_base=floating_base, merge_fixed=merge_fixed)
    except ModelFileError:
        raise
    except ModelError as exc:
        raise ModelFileError(f"URDF: {exc}") from None

    visuals = []
    for n, link in links.items():
        if world_is_root and n == "world":
            continue
        items = _visuals(link, f"URDF link {n!r}", materials, base_dir, package_dirs)
        if not items:
            continue
        f = model.frame(n)
        for T, geom in items:
            visuals.append((f.body, f.placement @ T, geom))
    return Model(model.name, model.bodies, model.frames, model.gravity, visuals=visuals)


def _add_joint(b: ModelBuilder, j: Element, parent: str | None, inertias) -> None:
    jn = j.get("name")
    where = f"URDF joint {jn!r}"
    jt = j.get("type")
    child = j.find("child").get("link")
    T = _origin(j, where)
    if jt == "floating":
        if parent is not None:
            raise ModelFileError(f"{where}: a floating joint is only allowed between the world "
                                 f"and the root link")
        joint = Joint(jn, JointType.FREE, T)
    elif jt == "fixed":
        joint = Joint(jn, JointType.FIXED, T)
    else:
        axis = _floats(j.find("axis"), "xyz", 3, (1.0, 0.0, 0.0), where)
        if np.linalg.norm(axis) < 1e-12:
            raise ModelFileError(f"{where}: the axis is zero")
        lim = j.find("limit")
        lo = hi = None
        vel = eff = None
        if lim is not None:
            if jt != "continuous":
                lo = _float(lim, "lower", 0.0, where, allow_inf=True)
                hi = _float(lim, "upper", 0.0, where, allow_inf=True)
                if lo > hi:
                    raise ModelFileError(f"{where}: lower limit {lo} above upper limit {hi}")
            vel = _float(lim, "velocity", math.inf, where, allow_inf=True)
            eff = _float(lim, "effort", math.inf, where, allow_inf=True)
            for what, val in (("velocity", vel), ("effort", eff)):
                if val < 0:
                    raise ModelFileError(f"{where}: negative {what} limit {val}")
        dyn = j.find("dynamics")
        damping = _float(dyn, "damping", 0.0, where)
        if damping < 0:
            raise ModelFileError(f"{where}: negative damping {damping}")
        jtype = JointType.PRISMATIC if jt == "prismatic" else JointType.REVOLUTE
        try:
            joint = Joint(jn, jtype, T, axis, lo, hi, vel, eff, None, damping)
        except ModelError as exc:
            raise ModelFileError(f"{where}: {exc}") from None
    b.add_body(child, parent, joint, inertia=inertias[child])
