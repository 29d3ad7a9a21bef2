"""``robodyn fk | jacobian | ik`` on a model, ``robodyn trim | modes`` on an aircraft."""

from __future__ import annotations

import numpy as np

from robodyn.errors import InputError

__all__ = ["add_parsers"]


def _fmt(a) -> str:
    return np.array2string(np.asarray(a), precision=6, suppress_small=True, max_line_width=100)


def _numbers(text: str, option: str, n: int) -> np.ndarray:
    """``n`` numbers from ``text`` ("0 0.5 -0.3" or "0,0.5,-0.3"), else an InputError."""
    try:
        x = np.array([float(v) for v in text.replace(",", " ").split()])
    except ValueError:
        raise InputError(f"{option} must be {n} numbers separated by spaces or commas, "
                         f"got {text!r}") from None
    if x.shape != (n,):
        raise InputError(f"{option} needs {n} numbers, got {x.size} in {text!r}")
    return x


def _q(model, text: str | None) -> np.ndarray:
    if text is None:
        return model.neutral()
    return _numbers(text, "--q", model.nq)


def _frame(model, name: str | None) -> str:
    if name is None:
        return "ee" if "ee" in model.frame_names else model.bodies[-1].name
    if name not in model.frame_names:
        ops = [f.name for f in model.frames if f.kind == "op"]
        rest = [n for n in model.frame_names if n not in ops]
        import difflib

        close = difflib.get_close_matches(name, model.frame_names, n=3)
        hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
        raise InputError(f"unknown frame {name!r}{hint}; operational frames: "
                         f"{', '.join(ops) or '(none)'}; bodies and joints: {', '.join(rest)}")
    return name


def _fk(args) -> int:
    import robodyn as rd
    from robodyn.cli.info import resolve_model

    model = resolve_model(args.model)
    q, frame = _q(model, args.q), _frame(model, args.frame)
    T = rd.frame_pose(model, q, frame)
    print(f"world_T_{frame} at q = {_fmt(q)}:")
    print(_fmt(T))
    print(f"position [m]: {_fmt(T[:3, 3])}")
    print(f"quaternion (w, x, y, z): {_fmt(rd.spatial.rotmat_to_quat(T[:3, :3]))}")
    return 0


def _jacobian(args) -> int:
    import robodyn as rd
    from robodyn.cli.info import resolve_model

    model = resolve_model(args.model)
    q, frame = _q(model, args.q), _frame(model, args.frame)
    J = rd.frame_jacobian(model, q, frame, reference=args.reference)
    print(f"J of {frame!r} ({args.reference}), rows [J_P; J_R], {J.shape[0]}×{J.shape[1]}:")
    print(_fmt(J))
    sv = np.linalg.svd(J, compute_uv=False)
    print(f"singular values: {_fmt(sv)}")
    return 0


def _ik(args) -> int:
    import robodyn as rd
    from robodyn.cli.info import resolve_model

    model = resolve_model(args.model)
    frame = _frame(model, args.frame)
    T = np.eye(4)
    T[:3, 3] = _numbers(args.xyz, "--xyz", 3)
    if args.rpy:
        rpy = _numbers(args.rpy, "--rpy", 3)
        T[:3, :3] = rd.spatial.euler_to_rotmat(rpy[::-1], "zyx")
    mode = "pose" if args.rpy else "position"
    res = rd.inverse_kinematics(model, frame, T, q0=_q(model, args.q), mode=mode)
    print(f"success: {res.success}  iterations: {res.iterations}  "
          f"position error: {res.position_error:.2e} m  "
          f"rotation error: {res.rotation_error:.2e} rad")
    print(f"q = {_fmt(res.q)}")
    return 0 if res.success else 1


def _aircraft(name: str):
    import robodyn as rd

    fw = rd.fixedwing
    if name.endswith(".toml"):
        return fw.load_aircraft(name)
    builtins = {"techpod": fw.techpod, "aerosonde": fw.aerosonde}
    if name not in builtins:
        raise InputError(f"unknown aircraft {name!r}; use one of {sorted(builtins)} "
                         "or a .toml file")
    return builtins[name]()


def _trim(args) -> int:
    import robodyn as rd

    ac = _aircraft(args.aircraft)
    res = rd.fixedwing.trim(ac, args.airspeed, flight_path_angle=np.radians(args.gamma),
                            turn_radius=args.turn_radius)
    R = args.turn_radius
    turn = ("straight flight" if R is None else
            f"turn radius {abs(R):g} m, turning {'right' if R > 0 else 'left'} "
            f"({'clockwise' if R > 0 else 'counter-clockwise'} seen from above; "
            "--turn-radius > 0 turns right, < 0 left)")
    print(f"trim of {args.aircraft} at {args.airspeed} m/s, γ = {args.gamma}°, {turn}")
    print(f"  α = {np.degrees(res.alpha):.4f}°  β = {np.degrees(res.beta):.4f}°  "
          f"φ = {np.degrees(res.phi):.4f}°  θ = {np.degrees(res.theta):.4f}°")
    print("  inputs, normalized (throttle 0…1; surfaces −1…1 of their maximum deflection):")
    defl = np.degrees(res.deflections)
    for i, (k, v) in enumerate(res.named_inputs.items()):
        extra = f"   = {defl[i - 1]: .4f}° deflection" if i > 0 else ""
        print(f"  {k:<10} {v: .6f}{extra}")
    print(f"  residual {res.residual:.1e}")
    return 0


def _modes(args) -> int:
    import robodyn as rd

    ac = _aircraft(args.aircraft)
    res = rd.fixedwing.trim(ac, args.airspeed)
    print(f"modes of {args.aircraft} in level flight at {args.airspeed} m/s:")
    print(rd.fixedwing.modes(ac, res).table())
    return 0


def add_parsers(sub) -> None:
    for name, func, helptext in (("fk", _fk, "pose of a frame at q"),
                                 ("jacobian", _jacobian, "geometric Jacobian of a frame at q")):
        p = sub.add_parser(name, help=helptext, description=helptext.capitalize() + ".")
        p.add_argument("model", help="model file (.urdf, .xml) or built-in name, e.g. irb120")
        p.add_argument("--q", help="joint coordinates, e.g. '0 0.5 -0.3 0 0.2 0' or "
                                   "-0.3,0,0,0,0,0 (default neutral)")
        p.add_argument("--frame", help="frame name (default 'ee' or the last body; "
                                       "`robodyn info MODEL --frames` lists them)")
        if name == "jacobian":
            p.add_argument("--reference", default="world_aligned",
                           choices=("world_aligned", "world", "local"))
        p.set_defaults(func=func)
    p = sub.add_parser("ik", help="inverse kinematics to a position (and orientation)",
                       description="Solve IK for a frame to reach --xyz (and --rpy).")
    p.add_argument("model", help="model file or built-in name")
    p.add_argument("--xyz", required=True, help="target position [m], e.g. '0.4 0.1 0.5'")
    p.add_argument("--rpy", help="target roll pitch yaw [rad] (URDF convention)")
    p.add_argument("--frame", help="frame name (default 'ee' or the last body)")
    p.add_argument("--q", help="initial guess (default neutral)")
    p.set_defaults(func=_ik)
    p = sub.add_parser("trim", help="trim an aircraft", description="Trim an aircraft.")
    p.add_argument("aircraft", help="techpod, aerosonde or an aircraft .toml file")
    p.add_argument("--airspeed", type=float, required=True, help="airspeed [m/s]")
    p.add_argument("--gamma", type=float, default=0.0, help="flight-path angle [deg]")
    p.add_argument("--turn-radius", type=float, default=None,
                   help="coordinated turn radius [m]: > 0 turns right, < 0 left")
    p.set_defaults(func=_trim)
    p = sub.add_parser("modes", help="an aircraft's five classical modes",
                       description="Linearize at a level trim and list the modes.")
    p.add_argument("aircraft", help="techpod, aerosonde or an aircraft .toml file")
    p.add_argument("--airspeed", type=float, default=13.0, help="airspeed [m/s] (default 13)")
    p.set_defaults(func=_modes)
