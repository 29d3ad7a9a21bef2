"""Plots of runs, vehicles and modes (matplotlib, the ``plot`` extra), in one style.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot
(no global figure state, no GUI backend: it works headless) and draws inside
:func:`style`, whose rcParams (:data:`STYLE`) are restored afterwards. Axes are
labeled with units, lines named in a legend where there are several.

- :func:`plot_trajectory` — time histories of a :class:`~robodyn.sim.Trajectory`:
  states ``"x"`` (or ``"q"``, ``"v"`` of a robot), inputs ``"u"``, or any logged signal
  by name; named after the system's joints / states where it knows them;
- :func:`plot_tracking` — actual against reference, and the error norm ‖r − r_ref‖;
- :func:`plot_contact_forces` — normal forces F_n and the friction-cone margin
  μ F_n − ‖F_t‖ (or the ratio ‖F_t‖/F_n) of the logged ``contact_force``;
- :func:`plot_rotor_speeds` — a multicopter's rotor speeds (state, or commands);
- :func:`plot_performance` — an aircraft's power, thrust/drag and climb curves vs airspeed;
- :func:`plot_poles` — the pole map of a linearization or its modes, names annotated;
- :func:`save` — PNG or SVG by the suffix, at :data:`DPI`;
- :func:`label_problems` — what a figure's axes lack (quantity and unit on every axis,
  a readable title, a 3-D axis not stretched onto a tiny range); :func:`min_span` widens
  an axis so that small transients are not magnified.

>>> import numpy as np
>>> from robodyn.sim import Trajectory
>>> tr = Trajectory(np.linspace(0, 1, 5), np.c_[np.arange(5.0), np.ones(5)], np.zeros((5, 1)))
>>> fig = plot_trajectory(tr, "x", labels=["a", "b"], unit="m")
>>> ax = fig.axes[0]
>>> ax.get_xlabel(), ax.get_ylabel(), ax.lines[0].get_ydata().tolist()
('t [s]', 'x [m]', [0.0, 1.0, 2.0, 3.0, 4.0])
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError, ShapeError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from robodyn.fixedwing.aircraft import Aircraft
    from robodyn.fixedwing.linearize import Linearization
    from robodyn.fixedwing.modes import Modes
    from robodyn.fixedwing.rollout import FastTrajectory
    from robodyn.rotorcraft.vehicle import Multirotor
    from robodyn.sim.legged import LeggedRun
    from robodyn.sim.system import System
    from robodyn.sim.trajectory import Trajectory

__all__ = [
    "DPI",
    "STYLE",
    "label_problems",
    "min_span",
    "plot_contact_forces",
    "plot_performance",
    "plot_poles",
    "plot_rotor_speeds",
    "plot_tracking",
    "plot_trajectory",
    "save",
    "style",
]

DPI = 120
"""Resolution of saved PNGs [dots per inch]."""

STYLE: dict = {
    "figure.figsize": (7.0, 4.0),
    "figure.dpi": 100,
    "figure.constrained_layout.use": True,
    "font.size": 9.0,
    "axes.titlesize": "large",
    "axes.titleweight": "bold",
    "axes.labelsize": "medium",
    "axes.grid": True,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.4,
    "lines.markersize": 7.0,
    "legend.fontsize": "small",
    "legend.frameon": False,
    "savefig.dpi": DPI,
    "savefig.bbox": "tight",
    "svg.hashsalt": "robodyn",
    "svg.fonttype": "none",
}
"""The rcParams every plot is drawn and saved under (see :func:`style`)."""


def _mpl():
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError('plots need matplotlib: pip install "robodyn[plot]"') from exc
    return matplotlib, Figure


@contextlib.contextmanager
def style(**overrides: Any) -> Iterator[dict]:
    """Draw (and save) under :data:`STYLE` (plus ``overrides``); rcParams are restored after.

    >>> import matplotlib
    >>> before = matplotlib.rcParams["axes.grid"]
    >>> with style() as rc:
    ...     inside = matplotlib.rcParams["axes.grid"]
    >>> inside, matplotlib.rcParams["axes.grid"] == before, rc["savefig.dpi"]
    (True, True, 120)
    """
    matplotlib, _ = _mpl()
    rc = {**STYLE, **overrides}
    with matplotlib.rc_context(rc):
        yield rc


def _figure(nrows: int = 1, height: float | None = None, sharex: bool = True, width=None):
    _, Figure = _mpl()
    w, h = STYLE["figure.figsize"]
    fig = Figure(figsize=(width or w, height or (h if nrows == 1 else 2.6 * nrows)))
    axes = fig.subplots(nrows, 1, sharex=sharex, squeeze=False)[:, 0]
    return fig, list(axes)


def _legend(ax, n: int) -> None:
    if n > 6:      # many lines: beside the axes, not over the data
        ax.legend(ncols=1 if n <= 16 else 2, loc="center left", bbox_to_anchor=(1.01, 0.5))
    elif n > 1:
        ax.legend(loc="best")


def _unit_label(name: str, unit: str | None) -> str:
    return f"{name} [{unit}]" if unit else name


# -- names and units of what a system logs ---------------------------------------------

_MULTIROTOR_X = (("x", "m"), ("y", "m"), ("z", "m"), ("ξ0", "-"), ("ξ1", "-"), ("ξ2", "-"),
                 ("ξ3", "-"), ("v_x", "m/s"), ("v_y", "m/s"), ("v_z", "m/s"),
                 ("ω_x", "rad/s"), ("ω_y", "rad/s"), ("ω_z", "rad/s"))
_FIXEDWING_UNITS = {"u": "m/s", "v": "m/s", "w": "m/s", "p": "rad/s", "q": "rad/s",
                    "r": "rad/s", "phi": "rad", "theta": "rad", "psi": "rad", "north": "m",
                    "east": "m", "down": "m", "throttle": "-", "aileron": "-", "elevator": "-",
                    "rudder": "-"}


def _robot_names(model) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(q names and units, v names and units) of a robot model, in the order of q and v."""
    from robodyn.model.joint import JointType

    qn: list = [None] * model.nq
    vn: list = [None] * model.nv
    for b in model.bodies:
        j = b.joint
        if j.type == JointType.FIXED or j.nq == 0:
            continue
        qs, vs = model.q_slice(j.name), model.v_slice(j.name)
        if j.type == JointType.FREE:
            qpart = [(f"{j.name}.{c}", "m") for c in "xyz"] + \
                [(f"{j.name}.ξ{k}", "-") for k in range(4)]
            vpart = [(f"{j.name}.v_{c}", "m/s") for c in "xyz"] + \
                [(f"{j.name}.ω_{c}", "rad/s") for c in "xyz"]
        else:
            lin = j.type == JointType.PRISMATIC
            qpart = [(j.name, "m" if lin else "rad")]
            vpart = [(j.name, "m/s" if lin else "rad/s")]
        qn[qs] = qpart
        vn[vs] = vpart
    qn = [n or (f"q[{i}]", None) for i, n in enumerate(qn)]
    vn = [n or (f"v[{i}]", None) for i, n in enumerate(vn)]
    return qn, vn


def _known_names(system, what: str, ncols: int) -> list[tuple[str, str | None]] | None:
    """[(name, unit)] of the columns of ``what`` for a system robodyn knows, else None."""
    if system is None:
        return None
    model = getattr(system, "model", None)
    if model is not None and hasattr(model, "joint_names") and hasattr(system, "actuated"):
        qn, vn = _robot_names(model)
        if what == "x":
            free = {n for n, u in vn if "." in n}
            return qn + [(n if n in free else f"d{n}/dt", u) for n, u in vn]
        if what == "q":
            return qn
        if what == "v":
            return vn
        if what == "u":
            tq = [(n, "N m" if u == "rad/s" else "N") for n, u in vn]
            return [tq[i] for i in np.asarray(system.actuated)]
        return None
    vehicle_mod = sys.modules.get("robodyn.rotorcraft.vehicle")   # no Multirotor without it
    if vehicle_mod is not None and isinstance(system, vehicle_mod.Multirotor):
        if what == "x":
            return list(_MULTIROTOR_X) + [(f"ω_rotor,{i + 1}", "rad/s")
                                          for i in range(system.nm)]
        if what == "u":
            return [(f"ω_cmd,{i + 1}", "rad/s") for i in range(system.n_rotors)]
        return None
    ac = getattr(system, "aircraft", system)
    sn, un = getattr(ac, "state_names", None), getattr(ac, "input_names", None)
    if what == "x" and sn is not None and len(sn) == ncols:
        return [(n, _FIXEDWING_UNITS.get(n)) for n in sn]
    if what == "u" and un is not None and len(un) == ncols:
        return [(n, _FIXEDWING_UNITS.get(n)) for n in un]
    return None


def _system_name(system) -> str:
    if system is None:
        return "the run"
    for obj in (getattr(system, "model", None), getattr(system, "params", None),
                getattr(system, "aircraft", None), system):
        name = getattr(obj, "name", None)
        if isinstance(name, str) and name:
            return name
    return type(system).__name__


def _as_run(tr):
    """(Trajectory-like, system or None) of a Trajectory, FastTrajectory or LeggedRun."""
    if hasattr(tr, "trajectory") and hasattr(tr, "system"):
        return tr.trajectory, tr.system
    if not all(hasattr(tr, a) for a in ("t", "x", "u")):
        raise InputError(f"expected a robodyn.sim.Trajectory (t, x, u), got {type(tr).__name__}")
    return tr, None


def _series(tr, what: str, system) -> tuple[np.ndarray, np.ndarray]:
    """(t (N,), values (N, k)) of ``what`` in ``tr``."""
    t = np.asarray(tr.t, dtype=float).reshape(-1)
    if what in ("q", "v"):
        model = getattr(system, "model", None)
        if model is None or not hasattr(model, "nq"):
            raise InputError(f"what={what!r} needs system= a RobotSystem (to split x into q, v)")
        x = np.asarray(tr.x, dtype=float)
        if x.shape[-1] != model.nq + model.nv:
            raise ShapeError(f"x has {x.shape[-1]} columns, the robot's nq + nv is "
                             f"{model.nq + model.nv}")
        y = x[:, : model.nq] if what == "q" else x[:, model.nq:]
    elif what in ("x", "u", "t"):
        y = np.asarray(getattr(tr, what), dtype=float)
    else:
        if hasattr(tr, "__getitem__"):
            y = tr[what]          # Trajectory: InputError naming the signals it has
        else:
            sig = getattr(tr, "signals", {}) or {}
            if what not in sig:
                raise InputError(f"no signal {what!r}; this trajectory has "
                                 f"{sorted(['t', 'x', 'u', *sig])}")
            y = sig[what]
        y = np.asarray(y, dtype=float)
    if y.shape[:1] != t.shape:
        raise ShapeError(f"{what!r} has {y.shape[:1]} rows, t has {t.shape[0]}")
    return t, y.reshape(t.shape[0], -1)


def plot_trajectory(tr: Trajectory | FastTrajectory | LeggedRun, what: str = "x",
                    indices: Sequence[int | str] | None = None,
                    labels: Sequence[str] | None = None, unit: str | Sequence[str] | None = None,
                    *, system: System | None = None, ax: Axes | None = None,
                    title: str | None = None) -> Figure:
    """Time histories of ``what`` in a run: "x", "u", a robot's "q" / "v", or a signal name.

    ``tr``: a :class:`~robodyn.sim.Trajectory` (or a fixed-wing ``FastTrajectory``, or a
    legged run, whose system it takes). A signal of shape (N, a, b, ...) is flattened to
    a·b·… columns, each one line. ``indices`` picks columns (ints, or their names);
    ``labels`` names the columns (one per column of ``what``, before ``indices``);
    ``unit``: one unit, or one per column. Names and units default to what ``system``
    knows: a :class:`~robodyn.sim.RobotSystem`'s joint names (q in m or rad, v in m/s or
    rad/s, u in N or N m), a multicopter's (r, ξ, v, ω, rotor speeds) and an aircraft's
    ``state_names`` / ``input_names``. ``ax``: draw into an existing axes.

    >>> import robodyn as rd
    >>> s = rd.sim.RobotSystem(rd.models.pendulum())
    >>> tr = rd.sim.simulate(s, s.state([0.5]), 0.2, 0.01)
    >>> ax = plot_trajectory(tr, "q", system=s).axes[0]
    >>> ax.get_ylabel(), ax.lines[0].get_label()
    ('q [rad]', 'hinge')
    """
    tr, sys2 = _as_run(tr)
    system = system if system is not None else sys2
    if not isinstance(what, str):
        raise InputError(f"what must be a name ('x', 'u', 'q', 'v' or a signal), got {what!r}")
    t, y = _series(tr, what, system)
    k = y.shape[1]
    known = _known_names(system, what, k)
    names = [n for n, _ in known] if known and len(known) == k else \
        ([what] if k == 1 else [f"{what}[{i}]" for i in range(k)])
    units: list[str | None] = [u for _, u in known] if known and len(known) == k else [None] * k
    if labels is not None:
        labels = [str(s) for s in labels]
        if len(labels) != k:
            raise ShapeError(f"labels must name the {k} columns of {what!r}, got {len(labels)}")
        names = labels
    if unit is not None:
        if isinstance(unit, str):
            units = [unit] * k
        else:
            units = [str(s) for s in unit]
            if len(units) != k:
                raise ShapeError(f"unit must be one string or {k} (one per column of {what!r}),"
                                 f" got {len(units)}")
    if indices is None:
        cols = list(range(k))
    else:
        cols = []
        for i in ([indices] if isinstance(indices, int | str) else indices):
            if isinstance(i, str):
                if i not in names:
                    raise InputError(f"no column {i!r} in {what!r}; columns are {names}")
                cols.append(names.index(i))
            elif isinstance(i, int | np.integer) and -k <= int(i) < k:
                cols.append(int(i) % k)
            else:
                raise InputError(f"index {i!r} out of range for the {k} columns of {what!r}")
        if not cols:
            raise InputError("indices is empty: pick at least one column")
    shown = list(dict.fromkeys(units[c] for c in cols))
    with style():
        if ax is None:
            fig, (ax,) = _figure()
        else:
            fig = ax.figure
        for c in cols:
            lab = names[c] if len(shown) == 1 or units[c] is None else f"{names[c]} [{units[c]}]"
            ax.plot(t, y[:, c], label=lab)
        ax.set_xlabel("t [s]")
        us = [u for u in shown if u]
        ax.set_ylabel(_unit_label(what, ", ".join(us) if us else None))
        ax.set_title(title if title is not None else f"{what} of {_system_name(system)}")
        _legend(ax, len(cols))
    return fig


def _check_series(t, a, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] != t.shape[0]:
        raise ShapeError(f"{name} must have shape (N, k) with N = {t.shape[0]} like t, "
                         f"got {a.shape}")
    if not np.isfinite(a).all():
        from robodyn.errors import NonFiniteError

        raise NonFiniteError(f"{name} contains NaN or infinity")
    return a


def plot_tracking(t: ArrayLike, actual: ArrayLike, reference: ArrayLike, unit: str = "m",
                  names: Sequence[str] | None = None,
                  *, title: str | None = None) -> Figure:
    """Tracking: each component of ``actual`` (solid) and ``reference`` (dashed), both (N, k)
    or (N,), and below the error norm e(t) = ‖r(t) − r_ref(t)‖ [unit].

    Lines of the top axes: actual_0, reference_0, actual_1, reference_1, …

    >>> import numpy as np
    >>> t = np.linspace(0, 1, 11)
    >>> fig = plot_tracking(t, np.c_[t, 0 * t], np.c_[t + 0.1, 0 * t])
    >>> float(fig.axes[1].lines[0].get_ydata().max()).__round__(12), fig.axes[1].get_ylabel()
    (0.1, '‖e‖ [m]')
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    r = _check_series(t, actual, "actual")
    ref = _check_series(t, reference, "reference")
    if r.shape != ref.shape:
        raise ShapeError(f"actual {r.shape} and reference {ref.shape} must have the same shape")
    k = r.shape[1]
    if names is None:
        names = list("xyz") if k == 3 else [f"r[{i}]" for i in range(k)] if k > 1 else ["r"]
    names = [str(n) for n in names]
    if len(names) != k:
        raise ShapeError(f"names must name the {k} components, got {len(names)}")
    e = np.linalg.norm(r - ref, axis=1)
    with style():
        fig, (a0, a1) = _figure(2, height=5.2)
        for i in range(k):
            (ln,) = a0.plot(t, r[:, i], label=names[i])
            a0.plot(t, ref[:, i], "--", color=ln.get_color(), label=f"{names[i]} ref",
                    linewidth=1.0)
        a0.set_ylabel(_unit_label("r", unit))
        a0.set_title(title or "Tracking: actual (solid) and reference (dashed)")
        _legend(a0, 2 * k)
        a1.plot(t, e, color="C3", label="‖e‖")
        a1.set_ylabel(_unit_label("‖e‖", unit))
        a1.set_xlabel("t [s]")
        a1.set_title(f"error norm: max {e.max():.3g} {unit}, rms {np.sqrt(np.mean(e**2)):.3g}"
                     f" {unit}".rstrip())
    return fig


def _cone_margin(F: np.ndarray, mu: float, axes: str = "xyz",
                normal: Sequence[float] = (0.0, 0.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """(F_n, μ F_n − ‖F_t‖) of contact forces F (..., len(axes)) on a plane of ``normal``:
    F_n = F·n, F_t = F − F_n n (both restricted to ``axes``)."""
    n = np.asarray(normal, dtype=float).reshape(-1)
    rows = ["xyz".index(c) for c in axes]
    nr = n[rows]
    if n.shape != (3,) or np.linalg.norm(nr) < 1e-12:
        raise InputError(f"the contact normal {n.tolist()} has no component along axes "
                         f"{axes!r}")
    nr = nr / np.linalg.norm(nr)
    fn = F @ nr
    ft = np.linalg.norm(F - fn[..., None] * nr, axis=-1)
    return fn, mu * fn - ft


def plot_contact_forces(tr: Trajectory | FastTrajectory | LeggedRun, mu: float | None = None,
                        frames: Sequence[str] | None = None, *,
                        axes: str | None = None, normal: Sequence[float] | None = None,
                        system: System | None = None, title: str | None = None) -> Figure:
    """Normal forces F_n [N] of each contact and, with ``mu``, the friction-cone margin
    μ F_n − ‖F_t‖ [N] (≥ 0: inside the cone), else the ratio ‖F_t‖/F_n [-].

    ``tr``: a run logging ``contact_force`` (N, n_c, len(axes)) — a
    :class:`~robodyn.sim.legged.LeggedRun` or a Trajectory of a
    :class:`~robodyn.sim.RobotSystem` with hard contacts (pass ``system``), which give
    the frames, the force axes ("xz" for the planar robot) and the plane's normal;
    else give ``frames``, ``axes`` (default "xyz") and ``normal`` (default +z). Samples
    where ``contact_active`` says a contact is open are left out (NaN).
    Lines: top F_n per contact, bottom the margin (or ratio) per contact, in ``frames``' order.
    """
    tr, sys2 = _as_run(tr)
    system = system if system is not None else sys2
    hard = getattr(system, "hard", None)
    t = np.asarray(tr.t, dtype=float).reshape(-1)
    F = np.asarray(tr["contact_force"] if hasattr(tr, "__getitem__")
                   else _series(tr, "contact_force", None)[1], dtype=float)
    if F.ndim == 2:
        F = F[:, None, :]
    if F.ndim != 3 or F.shape[0] != t.shape[0]:
        raise ShapeError(f"contact_force must have shape (N, n_contacts, n_axes), got {F.shape}")
    nc, na = F.shape[1:]
    if axes is None:
        axes = hard.axes if hard is not None else ("xyz" if na == 3 else None)
        if axes is None:
            raise InputError(f"contact_force has {na} components: say which with axes= "
                             "(e.g. 'xz')")
    axes = str(axes).lower()
    if len(axes) != na or any(c not in "xyz" for c in axes) or len(set(axes)) != na:
        raise InputError(f"axes must be {na} distinct letters of 'xyz' (one per force "
                         f"component), got {axes!r}")
    if frames is None:
        frames = list(hard.frames) if hard is not None else [f"contact {i}" for i in range(nc)]
    frames = [str(f) for f in frames]
    if len(frames) != nc:
        raise ShapeError(f"frames must name the {nc} contacts of contact_force, got "
                         f"{len(frames)}")
    if normal is None:
        normal = hard.plane.n if hard is not None else (0.0, 0.0, 1.0)
    if mu is not None and not (math.isfinite(mu) and mu >= 0):
        raise InputError(f"mu must be a non-negative friction coefficient, got {mu!r}")
    fn, margin = _cone_margin(F, 0.0 if mu is None else float(mu), axes, normal)
    ratio = None
    if mu is None:           # with μ = 0 the margin is −‖F_t‖
        ratio = np.where(fn > 0, -margin / np.where(fn > 0, fn, 1.0), np.nan)
    sig = getattr(tr, "signals", {}) or {}
    if "contact_active" in sig:
        act = np.asarray(sig["contact_active"], dtype=float).reshape(t.shape[0], -1)
        if act.shape[1] == nc:
            open_ = act < 0.5
            fn = np.where(open_, np.nan, fn)
            margin = np.where(open_, np.nan, margin)
            if ratio is not None:
                ratio = np.where(open_, np.nan, ratio)
    with style():
        fig, (a0, a1) = _figure(2, height=5.2)
        for i, f in enumerate(frames):
            a0.plot(t, fn[:, i], label=f)
        a0.set_ylabel("F_n [N]")
        a0.set_title(title or f"Contact forces (normal along {np.round(normal, 3).tolist()})")
        _legend(a0, nc)
        if mu is None:
            for i, f in enumerate(frames):
                a1.plot(t, ratio[:, i], label=f)
            a1.set_ylabel("‖F_t‖ / F_n [-]")
            a1.set_title("friction ratio (must stay below μ)")
        else:
            for i, f in enumerate(frames):
                a1.plot(t, margin[:, i], label=f)
            a1.axhline(0.0, color="k", linewidth=0.8, label="_cone")
            a1.set_ylabel("μ F_n − ‖F_t‖ [N]")
            low = np.nanmin(margin) if np.isfinite(margin).any() else math.nan
            a1.set_title(f"friction-cone margin, μ = {mu:g} (min {low:.3g} N; ≥ 0 inside)")
        _legend(a1, nc)
        a1.set_xlabel("t [s]")
    return fig


def plot_rotor_speeds(tr: Trajectory | FastTrajectory | LeggedRun, vehicle: Multirotor, *,
                      title: str | None = None) -> Figure:
    """Rotor speeds ω_i [rad/s] of a multicopter run, with the hover speeds (dotted) and the
    limits ω_min, ω_max where finite.

    With a motor time constant the speeds are states (x[13:], solid) and the commands
    u dashed; without, the rotor speeds are the commands clipped to [ω_min, ω_max] (the
    input the model applies). Lines: one per rotor (then the commands), then the references.

    >>> import robodyn as rd
    >>> hexa = rd.rotorcraft.hexacopter()
    >>> tr = rd.sim.simulate(hexa, hexa.hover_state(), 0.02, 0.01,
    ...                      controller=lambda t, x: hexa.hover_rotor_speeds())
    >>> ax = plot_rotor_speeds(tr, hexa).axes[0]
    >>> len(ax.lines) >= 6, ax.get_ylabel()
    (True, 'ω [rad/s]')
    """
    from robodyn.rotorcraft.vehicle import Multirotor

    if not isinstance(vehicle, Multirotor):
        raise InputError(f"vehicle must be a robodyn.rotorcraft Multirotor, got "
                         f"{type(vehicle).__name__}")
    tr, _ = _as_run(tr)
    t = np.asarray(tr.t, dtype=float).reshape(-1)
    n, p = vehicle.n_rotors, vehicle.params
    u = np.asarray(tr.u, dtype=float)
    x = np.asarray(tr.x, dtype=float)
    if u.shape != (t.shape[0], n):
        raise ShapeError(f"u must hold the {n} rotor-speed commands, shape ({t.shape[0]}, {n}),"
                         f" got {u.shape}")
    if x.shape != (t.shape[0], vehicle.nx):
        raise ShapeError(f"x must have shape ({t.shape[0]}, {vehicle.nx}) for {vehicle!r}, "
                         f"got {x.shape}")
    with style():
        fig, (ax,) = _figure()
        cmd = np.clip(u, p.omega_min, p.omega_max)
        lines = []
        if vehicle.nm:
            for i in range(n):
                lines.append(ax.plot(t, x[:, 13 + i], label=f"rotor {i + 1}")[0])
            for i in range(n):
                ax.plot(t, cmd[:, i], "--", color=lines[i].get_color(), linewidth=0.9,
                        label="_cmd" if i else "commands")
        else:
            for i in range(n):
                ax.plot(t, cmd[:, i], label=f"rotor {i + 1}")
        with contextlib.suppress(InputError):
            hov = vehicle.hover_rotor_speeds()
            for i, w in enumerate(np.unique(np.round(hov, 9))):
                ax.axhline(w, color="0.4", linestyle=":", linewidth=0.9,
                           label="hover" if i == 0 else "_hover")
        for lim, name in ((p.omega_min, "ω_min"), (p.omega_max, "ω_max")):
            if math.isfinite(lim) and lim > 0:
                ax.axhline(lim, color="C3", linestyle="-.", linewidth=0.9, label=name)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("ω [rad/s]")
        ax.set_title(title or f"Rotor speeds of {p.name}")
        _legend(ax, n + 1)
    return fig


def plot_performance(aircraft: Aircraft, airspeeds: ArrayLike | None = None, *,
                     altitude: float = 0.0,
                     title: str | None = None) -> Figure:
    """Level-flight performance of an aircraft against airspeed V [m/s]
    (:func:`robodyn.fixedwing.level_flight`): power required P = D V and available T V [W];
    drag D and full-throttle thrust T [N]; best climb rate (T − D) V / W and glide sink
    rate D V / W [m/s]; with the stall speed and the minimum-power (endurance) and
    minimum-drag (range) speeds marked.

    ``airspeeds`` default: from the stall speed to 1.2 × the top level speed.
    Lines per axes: [P_req, P_avail], [D, T], [climb, sink], then the markers.
    """
    from robodyn.fixedwing.performance import level_flight, performance

    if not (hasattr(aircraft, "wing_area") and hasattr(aircraft, "aero")):
        raise InputError(f"aircraft must be a robodyn.fixedwing Aircraft, got "
                         f"{type(aircraft).__name__}")
    perf = performance(aircraft, altitude)
    if airspeeds is None:
        top = perf.max_level_speed if math.isfinite(perf.max_level_speed) else \
            3.0 * perf.stall_speed
        V = np.linspace(perf.stall_speed * (1 + 1e-6), 1.2 * top, 160)
    else:
        V = np.asarray(airspeeds, dtype=float).reshape(-1)
        if V.size < 2 or not np.isfinite(V).all() or (V <= 0).any():
            raise InputError("airspeeds must be at least two positive finite speeds [m/s]")
    c = level_flight(aircraft, V, altitude)
    name = getattr(aircraft, "name", "aircraft")
    with style():
        fig, (a0, a1, a2) = _figure(3, height=7.5)
        a0.plot(V, c["power_required"], label="P required = D V")
        a0.plot(V, c["power_available"], label="P available = T V")
        a0.plot([perf.min_power_speed], [perf.min_power], "o", color="C2",
                label=f"min power, {perf.min_power_speed:.2f} m/s (endurance)")
        a0.set_ylabel("P [W]")
        a0.set_title(title or f"Performance of {name} (level flight, h = {altitude:g} m)")
        a1.plot(V, c["drag"], label="drag D")
        a1.plot(V, c["thrust_available"], label="thrust T (full throttle)")
        a1.plot([perf.min_drag_speed], [perf.min_drag], "o", color="C2",
                label=f"min drag, {perf.min_drag_speed:.2f} m/s (range)")
        a1.set_ylabel("F [N]")
        a2.plot(V, c["climb_rate"], label="best climb rate")
        a2.plot(V, c["sink_rate"], label="glide sink rate")
        a2.set_ylabel("climb / sink rate [m/s]")
        a2.set_xlabel("V [m/s]")
        for a in (a0, a1, a2):
            a.axvline(perf.stall_speed, color="0.4", linestyle=":", linewidth=0.9,
                      label=f"stall, {perf.stall_speed:.2f} m/s")
            _legend(a, 3)
    return fig


def _pole_sets(obj) -> list[tuple[str | None, np.ndarray]]:
    """[(name, eigenvalues)] of Modes, a Linearization, a LinearModel or a square A."""
    from robodyn.fixedwing.linearize import Linearization, LinearModel
    from robodyn.fixedwing.modes import Mode, modes

    if isinstance(obj, Linearization):
        obj = modes(obj)
    if isinstance(obj, Mapping) and obj and all(isinstance(m, Mode) for m in obj.values()):
        out, seen = [], set()
        for m in obj.values():
            if id(m) in seen:
                continue
            seen.add(id(m))
            ev = m.eigenvalues or (m.eigenvalue,)
            out.append((m.name, np.asarray(ev, dtype=complex)))
        return out
    if isinstance(obj, LinearModel):
        obj = obj.A
    A = np.asarray(obj)
    if A.ndim == 1:
        ev = A.astype(complex)
    elif A.ndim == 2 and A.shape[0] == A.shape[1] and A.shape[0] > 0:
        if not np.isfinite(A).all():
            from robodyn.errors import NonFiniteError

            raise NonFiniteError("A contains NaN or infinity")
        ev = np.linalg.eigvals(A.astype(float))
    else:
        raise ShapeError(f"plot_poles needs Modes, a Linearization, a LinearModel, a square "
                         f"matrix A or a vector of eigenvalues, got shape {A.shape}")
    return [(None, ev)]


def _draw_poles(ax, sets, damping_lines, radius, labels: bool) -> None:
    for i, (name, ev) in enumerate(sets):
        ax.plot(ev.real, ev.imag, "x", markersize=8, markeredgewidth=2, color=f"C{i % 10}",
                label=(name or "poles").replace("_", " ") if labels else "_poles")
        if name:
            k = int(np.argmax(ev.imag))
            ax.annotate(name.replace("_", " "), (ev[k].real, ev[k].imag),
                        textcoords="offset points", xytext=(4, 6), fontsize=8,
                        color=f"C{i % 10}", annotation_clip=True)
    for z in damping_lines:
        s, w = -z * radius, math.sqrt(1 - z * z) * radius
        ax.plot([0, s], [0, w], color="0.75", linewidth=0.7, label="_zeta")
        ax.plot([0, s], [0, -w], color="0.75", linewidth=0.7, label="_zeta")
        ax.annotate(f"ζ={z:g}", (s, w), fontsize=7, color="0.5", annotation_clip=True)
    ax.axvline(0.0, color="k", linewidth=0.8, label="_axis")
    ax.set_xlabel("Re λ [1/s]")
    ax.set_ylabel("Im λ [rad/s]")


def plot_poles(modes_or_A: Modes | Linearization | ArrayLike, *, ax: Axes | None = None,
               zoom: bool = True,
               damping_lines: Sequence[float] = (0.2, 0.5, 0.7, 0.9),
               title: str | None = None) -> Figure:
    """Pole map: eigenvalues λ = σ + iω_d of the linearized dynamics in the complex plane,
    one marker set per mode, named where known (:class:`~robodyn.fixedwing.Modes` or a
    :class:`~robodyn.fixedwing.Linearization`), with rays of constant damping
    ζ = −σ/|λ| (grey) and the imaginary axis. Also takes a square A or eigenvalues.

    ``zoom``: when some poles are ten times slower than the fastest (the phugoid and
    spiral next to the short period), a second axes shows the slow ones up close.
    Lines of each axes: the poles first (one line per mode, markers only), then the rays
    and the imaginary axis.

    >>> import numpy as np
    >>> ax = plot_poles(np.array([[0.0, 1.0], [-4.0, -0.4]])).axes[0]
    >>> sorted(ax.lines[0].get_ydata().round(4).tolist()), ax.get_xlabel()
    ([-1.99, 1.99], 'Re λ [1/s]')
    """
    for z in damping_lines:
        if not 0 < z < 1:
            raise InputError(f"damping_lines must be in (0, 1), got {z!r}")
    sets = _pole_sets(modes_or_A)
    allev = np.concatenate([ev for _, ev in sets])
    if not np.isfinite(allev).all():
        from robodyn.errors import NonFiniteError

        raise NonFiniteError("eigenvalues contain NaN or infinity")
    mag = np.abs(allev)
    big = float(mag.max()) or 1.0
    slow = mag[mag < 0.1 * big]
    two = zoom and ax is None and slow.size > 0 and slow.max() > 0
    with style():
        if ax is None:
            _, Figure = _mpl()
            fig = Figure(figsize=(10.5, 4.6) if two else (6.4, 4.8))
            axs = fig.subplots(1, 2 if two else 1, squeeze=False)[0]
            ax = axs[0]
        else:
            fig, axs = ax.figure, [ax]
        _draw_poles(ax, sets, damping_lines, 1.1 * big, True)
        ax.set_title(title or "Poles (× : eigenvalues of A)")
        _legend(ax, len(sets))
        if two:
            r = 1.3 * float(slow.max())
            az = axs[1]
            _draw_poles(az, sets, damping_lines, 3 * r, False)
            right = float(allev.real[mag < 0.1 * big].max())
            az.set_xlim(-r, max(0.35 * r, right + 0.25 * r))
            az.set_ylim(-r, r)
            az.set_title(f"slow poles, |λ| < {r:.3g} 1/s")
    return fig


_FORMATS = {".png": "png", ".svg": "svg"}


def save(fig: Figure, path: str | os.PathLike, *, dpi: int | None = None) -> Path:
    """Write ``fig`` to ``path`` as PNG or SVG (by the suffix) at ``dpi`` (default
    :data:`DPI`) under :func:`style`; makes the parent folder; returns the path.

    >>> import tempfile, pathlib, numpy as np
    >>> fig = plot_poles(np.diag([-1.0, -2.0]))
    >>> p = save(fig, pathlib.Path(tempfile.mkdtemp()) / "poles.svg")
    >>> p.read_bytes()[:5] in (b"<?xml", b"<svg ")
    True
    """
    path = Path(path)
    fmt = _FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise InputError(f"save() writes .png or .svg files, got {os.fspath(path)!r}")
    if not hasattr(fig, "savefig"):
        raise InputError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"Date": None} if fmt == "svg" else {"Software": "robodyn (matplotlib)"}
    with style():
        fig.savefig(path, format=fmt, dpi=dpi or DPI, metadata=meta)
    return path


# -- checks of a figure's axes ---------------------------------------------------------

MIN_TITLE_PT = 10.0
"""Smallest title font size [pt] :func:`label_problems` accepts."""

MIN_3D_SPAN_RATIO = 0.25
"""A 3-D axis must span at least this fraction of the widest one (see :func:`label_problems`)."""

_QUANTITY_UNIT = re.compile(r"^(?P<q>.*\S)\s+\[(?P<u>[^\[\]]+)\]$")


def _has_quantity_and_unit(label: str) -> bool:
    m = _QUANTITY_UNIT.match(label.strip())
    return bool(m) and any(c.isalpha() for c in m["q"])


def label_problems(fig: Figure) -> list[str]:
    """What keeps ``fig`` from being read on its own; an empty list when nothing does.

    Every axis with data has a label "quantity [unit]" ("[-]" for a ratio); an x axis
    shared with a labeled one (the panels above the bottom one) may leave it out; titles
    are at least :data:`MIN_TITLE_PT`; the axes of a 3-D plot each span at least
    :data:`MIN_3D_SPAN_RATIO` of the widest (else a centimetre looks like a metre).

    >>> import numpy as np
    >>> fig, (ax,) = _figure(1)
    >>> _ = ax.plot([0, 1], [0, 1]); _ = ax.set(xlabel="t [s]", ylabel="deg")
    >>> label_problems(fig)
    ["axes 0: y label 'deg' needs a quantity and a unit, e.g. 'roll φ [deg]'"]
    >>> _ = ax.set_ylabel("roll φ [deg]"); label_problems(fig)
    []
    """
    problems = []
    sup = getattr(fig, "_suptitle", None)
    if sup is not None and sup.get_text() and sup.get_fontsize() < MIN_TITLE_PT:
        problems.append(f"figure title {sup.get_text()!r} is {sup.get_fontsize():g} pt")
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
    for i, ax in enumerate(axes):
        if not ax.has_data():
            continue
        name = f"axes {i}" + (f" ({ax.get_title()!r})" if ax.get_title() else "")
        title = ax.title
        if title.get_text() and title.get_fontsize() < MIN_TITLE_PT:
            problems.append(f"{name}: title is {title.get_fontsize():g} pt "
                            f"(at least {MIN_TITLE_PT:g})")
        names = ["x", "y", "z"] if hasattr(ax, "get_zlabel") else ["x", "y"]
        for a in names:
            label = getattr(ax, f"get_{a}label")()
            if _has_quantity_and_unit(label):
                continue
            if a == "x" and not label and any(
                    _has_quantity_and_unit(o.get_xlabel())
                    for o in ax.get_shared_x_axes().get_siblings(ax) if o is not ax):
                continue
            problems.append(f"{name}: {a} label {label!r} needs a quantity and a unit, "
                            "e.g. 'roll φ [deg]'" if label else
                            f"{name}: no {a} label (quantity [unit])")
        if len(names) == 3:
            spans = [abs(float(np.diff(getattr(ax, f"get_{a}lim")())[0])) for a in names]
            widest = max(spans)
            for a, sp in zip(names, spans):
                if sp < MIN_3D_SPAN_RATIO * widest:
                    problems.append(f"{name}: the {a} axis spans {sp:.3g}, the widest "
                                    f"{widest:.3g}: use min_span() or equal scaling")
    return problems


def min_span(ax: Axes, span: float, axis: str = "y") -> None:
    """Widen ``axis`` ("x", "y" or "z") of ``ax`` to at least ``span`` (data units) around
    the middle of its current limits, so that a small transient is drawn small.

    >>> fig, (ax,) = _figure(1)
    >>> _ = ax.plot([0, 1], [1.0, 1.01]); min_span(ax, 0.5)
    >>> [round(float(v), 3) for v in ax.get_ylim()]
    [0.755, 1.255]
    """
    if axis not in ("x", "y", "z"):
        raise InputError(f"axis must be 'x', 'y' or 'z', got {axis!r}")
    lo, hi = getattr(ax, f"get_{axis}lim")()
    if hi - lo < span:
        mid = 0.5 * (lo + hi)
        getattr(ax, f"set_{axis}lim")(mid - 0.5 * span, mid + 0.5 * span)

