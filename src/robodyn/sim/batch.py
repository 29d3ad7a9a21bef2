"""Batched rollouts: many initial states, parameter sets or controllers at once.

Three ways to run B rollouts, same results:

- ``"vectorized"``: one :func:`~robodyn.sim.loop.simulate` of the stacked state
  (B, nx) — for a ``batched`` system (its f takes stacked states, e.g. a
  :class:`~robodyn.sim.robot.RobotSystem` whose ABA runs the batch compiled)
  and a controller that is ``batched`` too (or none);
- ``"loop"``: one run after the other in this process;
- ``executor=``: any :class:`concurrent.futures.Executor` (a process pool; a
  Dask ``Client`` or ``client.get_executor()``; a Ray executor) receives
  chunks of rollouts; systems and controllers must then pickle.

Each rollout gets its own copy of a shared controller (controllers keep state).

>>> import numpy as np
>>> class Decay:
...     nx, nu, batched = 1, 0, True
...     def f(self, t, x, u):
...         return -x
>>> trs = simulate_batch(Decay(), [[1.0], [2.0]], 1.0, 0.01)
>>> [round(float(tr.x[-1, 0]), 6) for tr in trs]
[0.367879, 0.735759]
"""

from __future__ import annotations

import copy
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError
from robodyn.sim.loop import simulate
from robodyn.sim.trajectory import Trajectory

if TYPE_CHECKING:
    from collections.abc import Callable
    from concurrent.futures import Executor
    from typing import TypeAlias

    from robodyn.sim.integrators import Integrator
    from robodyn.sim.system import Controller, System

    ControllerArg: TypeAlias = Controller | Callable[[float, FloatArray], ArrayLike]

__all__ = ["simulate_batch"]


def _as_list(obj, n: int, what: str) -> list:
    if isinstance(obj, list | tuple):
        if len(obj) != n:
            raise InputError(f"{what}: got {len(obj)} for {n} rollouts")
        return list(obj)
    return [obj] * n


def _run_chunk(systems, x0s, controllers, t_final, dt, integrator, kwargs):
    return [simulate(s, x, t_final, dt, c, integrator, **kwargs)
            for s, x, c in zip(systems, x0s, controllers)]


def _split(tr: Trajectory, B: int) -> list[Trajectory]:
    out = []
    for b in range(B):
        sig = {}
        for k, v in tr.signals.items():
            sig[k] = v[:, b] if v.ndim >= 2 and v.shape[1] == B else v
        info = dict(tr.info, batch_index=b, batch_size=B, mode="vectorized")
        out.append(Trajectory(tr.t, tr.x[:, b], tr.u[:, b], sig, info))
    return out


def simulate_batch(system: System | Sequence[System], x0: ArrayLike, t_final: float, dt: float,
                   controller: ControllerArg | Sequence[ControllerArg] | None = None,
                   integrator: str | Integrator = "rk4", *, mode: str = "auto",
                   executor: Executor | None = None,
                   chunksize: int | None = None, **kwargs: Any) -> list[Trajectory]:
    """B rollouts of :func:`~robodyn.sim.loop.simulate`; returns B trajectories in order.

    ``system``: one system, or a sequence of B (parameter sets); ``x0``: (B, nx),
    or one state (nx,) for B systems; ``controller``: one (copied per rollout,
    or shared when vectorized) or a sequence of B; ``mode``: "auto"
    (vectorized when possible, else the executor or a loop), "vectorized" or
    "loop"; ``executor``: a :class:`concurrent.futures.Executor` (anything with
    ``submit``) that runs chunks of ``chunksize`` rollouts; other keywords go
    to :func:`simulate` (``progress`` defaults to False).
    """
    kwargs.setdefault("progress", False)
    x0 = np.asarray(x0, dtype=float)
    many_sys = isinstance(system, list | tuple)
    if x0.ndim == 1:
        if not many_sys:
            raise InputError("x0 must be (B, nx) when one system is given")
        x0 = np.broadcast_to(x0, (len(system), x0.shape[0]))
    if x0.ndim != 2:
        raise InputError(f"x0 must have shape (B, nx), got {x0.shape}")
    B = x0.shape[0]
    if mode not in ("auto", "vectorized", "loop"):
        raise InputError(f"mode must be 'auto', 'vectorized' or 'loop', got {mode!r}")
    can_vec = (not many_sys and getattr(system, "batched", False)
               and not isinstance(controller, list | tuple)
               and (controller is None or getattr(controller, "batched", False)))
    if mode == "vectorized" and not can_vec:
        raise InputError("vectorized rollouts need one system with batched = True and one "
                         "batched controller (or none); use mode='loop' or an executor")
    if mode == "vectorized" or (mode == "auto" and can_vec and executor is None):
        tr = simulate(system, x0, t_final, dt, controller, integrator, **kwargs)
        return _split(tr, B)
    systems = _as_list(system, B, "system")
    if isinstance(controller, list | tuple):
        controllers = _as_list(controller, B, "controller")
    else:
        controllers = [None if controller is None else copy.deepcopy(controller)
                       for _ in range(B)]
    if executor is None:
        trs = _run_chunk(systems, list(x0), controllers, t_final, dt, integrator, kwargs)
        for tr in trs:
            tr.info["mode"] = "loop"
        return trs
    if not hasattr(executor, "submit"):
        raise InputError(f"executor must have submit() (a concurrent.futures.Executor), "
                         f"got {type(executor).__name__}")
    if chunksize is None:
        chunksize = max(1, B // (4 * (os.cpu_count() or 1)))
    futures = []
    for lo in range(0, B, chunksize):
        hi = min(B, lo + chunksize)
        futures.append(executor.submit(_run_chunk, systems[lo:hi], list(x0[lo:hi]),
                                       controllers[lo:hi], t_final, dt, integrator, kwargs))
    trs: list[Trajectory] = []
    for fut in futures:
        trs.extend(fut.result())
    for tr in trs:
        tr.info["mode"] = "executor"
    return trs


def stack(trajectories: Sequence[Trajectory]) -> np.ndarray:
    """The states of equally long trajectories stacked (B, N, nx)."""
    return np.stack([tr.x for tr in trajectories])
