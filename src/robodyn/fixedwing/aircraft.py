"""Aircraft descriptions: a parameter dataclass with units, built-ins and file loading.

An :class:`Aircraft` is immutable: mass properties, geometry, an aerodynamic
model (any callable of :mod:`robodyn.fixedwing.aero`) and a propulsion model.
The inputs are normalized, u = (δt, δa, δe, δr) with throttle δt ∈ [0, 1] and
surfaces in [−1, 1]; a surface deflects ``max_deflection`` [rad] at ±1.
It is a :class:`robodyn.sim.System` (no wind): ``f(t, x, u)`` is the 12-state
model of :mod:`robodyn.fixedwing.eom`.

>>> ac = techpod()
>>> ac.mass, ac.span, round(float(ac.inertia[1, 1]), 4)
(2.65, 2.59, 0.3899)
>>> ac.input_names
('throttle', 'aileron', 'elevator', 'rudder')
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError, ModelFileError
from robodyn.fixedwing.aero import BeardMcLainAero, CoefficientModel, DragPolar, StallBlend
from robodyn.fixedwing.propulsion import QuadraticThrust

__all__ = [
    "INPUT_NAMES",
    "STATE_NAMES",
    "Aircraft",
    "aerosonde",
    "aircraft_from_dict",
    "aircraft_to_dict",
    "aircraft_to_toml",
    "load_aircraft",
    "techpod",
]

STATE_NAMES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "north", "east", "down")
INPUT_NAMES = ("throttle", "aileron", "elevator", "rudder")


def _unit(u: str, **kw):
    return field(metadata={"unit": u}, **kw)


@dataclass(frozen=True, eq=False)
class Aircraft:
    """A fixed-wing aircraft: mass [kg], inertia about the CG in body axes [kg m²]
    (I_xz is the product of inertia, J = [[Ixx, 0, −Ixz], [0, Iyy, 0], [−Ixz, 0, Izz]]),
    wing area S [m²], span b [m], mean chord c [m], air density ρ [kg/m³] (None: ISA
    at the aircraft's altitude), the speed V_ref [m/s] that makes the rates
    non-dimensional (None: the airspeed), full-scale surface deflections [rad]
    (aileron, elevator, rudder), gravity g [m/s²].
    """

    name: str
    mass: float = _unit("kg")
    Ixx: float = _unit("kg m^2")
    Iyy: float = _unit("kg m^2")
    Izz: float = _unit("kg m^2")
    Ixz: float = _unit("kg m^2")
    wing_area: float = _unit("m^2")
    span: float = _unit("m")
    chord: float = _unit("m")
    aero: object = _unit("-")
    propulsion: object = _unit("N")
    rho: float | None = _unit("kg/m^3", default=1.225)
    rate_reference_speed: float | None = _unit("m/s", default=None)
    max_deflection: tuple[float, float, float] = _unit(
        "rad", default=(math.radians(20.0),) * 3)
    gravity: float = _unit("m/s^2", default=9.81)

    nx = 12
    nu = 4
    ndx = 12

    def __post_init__(self):
        for name in ("mass", "Ixx", "Iyy", "Izz", "wing_area", "span", "chord", "gravity"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a positive finite number, got {v!r}")
        if self.Ixx * self.Izz - self.Ixz**2 <= 0:
            raise InputError("inertia is not positive definite: Ixx Izz - Ixz² <= 0")
        if not callable(self.aero) or not callable(self.propulsion):
            raise InputError("aero and propulsion must be callables (see robodyn.fixedwing.aero)")
        md = tuple(float(m) for m in self.max_deflection)
        if len(md) != 3 or min(md) <= 0:
            raise InputError(f"max_deflection must be 3 positive angles [rad], got {md}")
        object.__setattr__(self, "max_deflection", md)

    @property
    def inertia(self) -> np.ndarray:
        """J [kg m²] about the CG in body axes (x forward, y right, z down)."""
        return np.array([[self.Ixx, 0.0, -self.Ixz], [0.0, self.Iyy, 0.0],
                         [-self.Ixz, 0.0, self.Izz]])

    @property
    def weight(self) -> float:
        """W = m g [N]."""
        return self.mass * self.gravity

    @property
    def aspect_ratio(self) -> float:
        """AR = b²/S [-]."""
        return self.span**2 / self.wing_area

    @property
    def input_names(self) -> tuple[str, ...]:
        return INPUT_NAMES

    @property
    def state_names(self) -> tuple[str, ...]:
        return STATE_NAMES

    def deflections(self, u: ArrayLike) -> np.ndarray:
        """Surface deflections (δa, δe, δr) [rad] of normalized inputs u = (δt, a, e, r).

        >>> np.degrees(techpod().deflections([0.5, 1.0, -0.5, 0.0])).round(6)
        array([ 20., -10.,   0.])
        """
        u = np.asarray(u)
        return u[..., 1:4] * np.asarray(self.max_deflection)

    def f(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """ẋ = f(x, u) without wind (the System contract); see :func:`eom.dynamics`.

        Runs the compiled kernel when the aero and propulsion models offer one.
        """
        k = compiled_f(self)
        if k is not None:
            return k(x, u, None)
        from robodyn.fixedwing.eom import dynamics

        return dynamics(self, x, u)

    def replace(self, **changes: Any) -> Aircraft:
        """A copy with some parameters changed.

        >>> techpod().replace(mass=3.0).mass
        3.0
        """
        return replace(self, **changes)

    def __repr__(self) -> str:
        return (f"Aircraft({self.name!r}, m={self.mass} kg, S={self.wing_area} m², "
                f"b={self.span} m, c={self.chord} m)")


_NO_KERNEL = object()


def compiled_f(ac: Aircraft):
    """A cached ``f(x, u, wind_NED or None) -> ẋ`` on the compiled kernel, or None."""
    k = ac.__dict__.get("_kernel")
    if k is None:
        try:
            from robodyn.fixedwing._kernels import f_euler, pack

            P, AP, TP = pack(ac)
        except Exception:
            k = _NO_KERNEL
        else:
            co = np.empty(6)
            zero = np.zeros(3)

            def k(x, u, wind):
                out = np.empty(12)
                w = zero if wind is None else np.asarray(wind, dtype=np.float64)
                f_euler(P, AP, TP, np.asarray(x, dtype=np.float64),
                        np.asarray(u, dtype=np.float64), w, out, co)
                return out
        object.__setattr__(ac, "_kernel", k)
    return None if k is _NO_KERNEL else k


def techpod(moment_axes: str = "body") -> Aircraft:
    """The course's Techpod (Robot Dynamics, exercise 5), exactly as the exercise models it.

    S = 0.47 m², b = 2.59 m, c = 0.18 m, m = 2.65 kg, Ixx = 0.1512·1.1,
    Iyy = 0.2785·1.4, Izz = 0.3745·1.4 kg m², ρ = 1.225 kg/m³. The force
    coefficients are in stability axes and rotated to body axes,
    F_A = q̄ S H_S2B (−c_D, c_Y, −c_L) with H_S2B = [[cα, 0, −sα], [0, 1, 0], [sα, 0, cα]];
    the moment coefficients are used in body axes without rotation,
    M_A = q̄ S (b c_l, c c_m, b c_n), and the rates are the body rates over
    the fixed 14 m/s (p̂ = b p/(2·14), q̂ = c q/(2·14), r̂ = b r/(2·14)):

    c_D = 0.136022 − 0.673703 α + 5.454566 α²,
    c_L = 0.212658 + 10.806029 α − 46.832356 α² + 60.601712 α³,
    c_m = 0.043501 − 2.969031 α − 106.154115 q̂ + 6.130783 δe,
    c_l = −0.015419 β − 0.164692 p̂ + 0.011685 r̂ + 0.0285 (δa,R − δa,L),
    c_n = 0.042987 β − 0.083853 p̂ − 0.082678 r̂ + 0.06 δr, c_Y = 0;
    with δa,R = δa and δa,L = −δa the aileron term is 0.057 δa. Thrust
    14.721734 N × throttle along body x; surfaces ±20° at full input.

    ``moment_axes="stability"`` is a variant, not the exercise: the moment
    coefficients and the rates p̂, r̂ are taken in stability axes too (the
    Techpod of earlier robodyn releases; its lateral modes differ, the spiral most).

    >>> techpod().rate_reference_speed, techpod().aero.axes
    (14.0, 'body')
    >>> techpod(moment_axes="stability").aero.axes
    'stability'
    """
    if moment_axes not in ("body", "stability"):
        raise InputError(f"moment_axes must be 'body' (the exercise) or 'stability', "
                         f"got {moment_axes!r}")
    aero = CoefficientModel.from_dict(
        {
            "CD": {"alpha": [0.136022, -0.673703, 5.454566]},
            "CL": {"alpha": [0.212658, 10.806029, -46.832356, 60.601712]},
            "Cm": {"alpha": [0.043501, -2.969031], "q_hat": -106.154115, "delta_e": 6.130783},
            "Cl": {"beta": -0.015419, "p_hat": -0.164692, "r_hat": 0.011685,
                   "delta_a": 2 * 0.0285},
            "Cn": {"beta": 0.042987, "p_hat": -0.083853, "r_hat": -0.082678, "delta_r": 0.06},
        },
        axes=moment_axes,
    )
    return Aircraft(
        name="techpod", mass=2.65, Ixx=0.1512 * 1.1, Iyy=0.2785 * 1.4, Izz=0.3745 * 1.4,
        Ixz=0.0, wing_area=0.47, span=2.59, chord=0.180, aero=aero,
        propulsion=QuadraticThrust.constant(14.721734), rho=1.225, rate_reference_speed=14.0,
    )


def aerosonde() -> Aircraft:
    """The Aerosonde of Beard & McLain, *Small Unmanned Aircraft* (2012), app. E.

    m = 13.5 kg, Jx = 0.8244, Jy = 1.135, Jz = 1.759, Jxz = 0.1204 kg m²,
    S = 0.55 m², b = 2.8956 m, c = 0.18994 m, ρ = 1.2682 kg/m³; aerodynamics
    :class:`BeardMcLainAero` (plug-in), propeller T = ½ρ S_prop C_prop
    ((k_motor δt)² − V²) with S_prop = 0.2027 m², C_prop = 1, k_motor = 80.
    The values are those of the book's public parameter files (as reproduced in
    many course repositories); they were not checked against a printed copy
    here. The ±30° surface range for normalized inputs is robodyn's choice, not
    the book's (which works in radians directly); δe > 0 is trailing edge down
    (nose down), unlike the Techpod's elevator.

    >>> aerosonde().Ixz
    0.1204
    """
    return Aircraft(
        name="aerosonde", mass=13.5, Ixx=0.8244, Iyy=1.135, Izz=1.759, Ixz=0.1204,
        wing_area=0.55, span=2.8956, chord=0.18994, aero=BeardMcLainAero(),
        propulsion=QuadraticThrust.beard(0.2027, 1.0, 80.0, 1.2682), rho=1.2682,
        rate_reference_speed=None, max_deflection=(math.radians(30.0),) * 3,
    )


# ---------------------------------------------------------------- files

_SCALARS = ("mass", "Ixx", "Iyy", "Izz", "Ixz", "wing_area", "span", "chord", "rho",
            "rate_reference_speed", "gravity")


def aircraft_from_dict(data: Mapping) -> Aircraft:
    """Build an aircraft from a nested mapping (the layout of :func:`aircraft_to_dict`).

    >>> d = aircraft_to_dict(techpod())
    >>> float(aircraft_from_dict(d).aero.derivatives[4, 5])
    6.130783
    """
    d = dict(data)
    try:
        kw = {k: float(d.pop(k)) for k in list(d) if k in _SCALARS}
        name = str(d.pop("name", "aircraft"))
        if "max_deflection_deg" in d:
            kw["max_deflection"] = tuple(math.radians(float(v))
                                         for v in d.pop("max_deflection_deg"))
        aero_d = dict(d.pop("aero"))
        prop_d = dict(d.pop("propulsion"))
    except KeyError as exc:
        raise ModelFileError(f"aircraft description lacks the {exc.args[0]!r} section") from exc
    if d:
        raise ModelFileError(f"unknown aircraft keys {sorted(d)}")
    kind = aero_d.pop("type", "coefficients")
    if kind == "coefficients":
        opts: dict = {"axes": aero_d.pop("axes", "body")}
        if "stall" in aero_d:
            opts["stall"] = StallBlend(**aero_d.pop("stall"))
        if "drag_polar" in aero_d:
            opts["drag_polar"] = DragPolar(**aero_d.pop("drag_polar"))
        if "alpha_table" in aero_d:
            t = aero_d.pop("alpha_table")
            opts["alpha_table"] = (np.asarray(t["alpha"], float), np.asarray(t["values"], float))
        aero = CoefficientModel.from_dict(aero_d, **opts)
    elif kind == "beard_mclain":
        aero = BeardMcLainAero(**aero_d)
    else:
        raise ModelFileError(f"aero type {kind!r} unknown; choose 'coefficients' or 'beard_mclain'")
    ptype = prop_d.pop("type", "quadratic")
    if ptype != "quadratic":
        raise ModelFileError(f"propulsion type {ptype!r} unknown; choose 'quadratic'")
    prop = QuadraticThrust(**prop_d)
    if "rho" in kw and kw["rho"] <= 0:
        kw["rho"] = None
    return Aircraft(name=name, aero=aero, propulsion=prop, **kw)


def aircraft_to_dict(ac: Aircraft) -> dict:
    """A plain nested dict of an aircraft with a built-in aero and propulsion model.

    >>> aircraft_to_dict(techpod())["aero"]["axes"]
    'body'
    """
    out: dict = {"name": ac.name}
    for k in _SCALARS:
        v = getattr(ac, k)
        if v is not None:
            out[k] = float(v)
    out["max_deflection_deg"] = [math.degrees(v) for v in ac.max_deflection]
    a = ac.aero
    if isinstance(a, CoefficientModel):
        ad: dict = {"type": "coefficients", "axes": a.axes}
        ad.update(a.to_dict())
        if a.stall is not None:
            ad["stall"] = {"rate": a.stall.rate, "alpha0": a.stall.alpha0}
        if a.drag_polar is not None:
            dp = a.drag_polar
            ad["drag_polar"] = {"parasitic": dp.parasitic, "oswald": dp.oswald,
                                "aspect_ratio": dp.aspect_ratio}
        if a.alpha_table is not None:
            ad["alpha_table"] = {"alpha": a.alpha_table[0].tolist(),
                                 "values": a.alpha_table[1].tolist()}
    elif isinstance(a, BeardMcLainAero):
        ad = {"type": "beard_mclain"}
        ad.update({f.name: getattr(a, f.name) for f in fields(a)})
    else:
        raise InputError(f"cannot serialize aero model of type {type(a).__name__}")
    out["aero"] = ad
    p = ac.propulsion
    if not isinstance(p, QuadraticThrust):
        raise InputError(f"cannot serialize propulsion of type {type(p).__name__}")
    out["propulsion"] = {"type": "quadratic", **{f.name: getattr(p, f.name) for f in fields(p)}}
    return out


def _toml_value(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v))


def _toml_table(prefix: str, d: Mapping, lines: list[str]) -> None:
    subs = []
    for k, v in d.items():
        if isinstance(v, Mapping):
            subs.append((k, v))
        else:
            lines.append(f"{k} = {_toml_value(v)}")
    for k, v in subs:
        name = f"{prefix}.{k}" if prefix else k
        lines.append(f"\n[{name}]")
        _toml_table(name, v, lines)


def aircraft_to_toml(ac: Aircraft) -> str:
    """The aircraft as TOML text that :func:`load_aircraft` reads back.

    >>> print(aircraft_to_toml(techpod()).splitlines()[0])
    name = "techpod"
    """
    lines: list[str] = []
    _toml_table("", aircraft_to_dict(ac), lines)
    return "\n".join(lines) + "\n"


def load_aircraft(path: str | Path) -> Aircraft:
    """Load an aircraft from a TOML file (``.yaml``/``.yml`` too when PyYAML is installed).

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "techpod.toml"
    >>> _ = p.write_text(aircraft_to_toml(techpod()))
    >>> load_aircraft(p).wing_area
    0.47
    """
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ModelFileError(f"cannot read aircraft file {p}: {exc}") from exc
    if p.suffix in (".yaml", ".yml"):
        try:
            import yaml
        except ImportError as exc:
            raise ModelFileError("reading YAML needs PyYAML (pip install pyyaml)") from exc
        data = yaml.safe_load(text)
    else:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ModelFileError(f"{p}: invalid TOML: {exc}") from exc
    if not isinstance(data, Mapping):
        raise ModelFileError(f"{p}: expected a table at the top level")
    return aircraft_from_dict(data)
