"""The log of a run: times, states, inputs and named signals, saved as .npz or Parquet.

A :class:`Trajectory` holds N samples: ``t`` (N,), ``x`` (N, nx), ``u`` (N, nu)
(the input held over [t_k, t_k+1); the last row repeats the last input), and
``signals``, a dict of arrays (N, ...) that controllers and systems publish.
``info`` records how it was made (integrator, dt, steps, wall time, the
real-time factor = simulated time / wall time).

>>> import numpy as np
>>> tr = Trajectory(np.arange(3.0), np.zeros((3, 2)), np.ones((3, 1)),
...                 {"err": np.array([0.3, 0.2, 0.1])})
>>> len(tr), tr.nx, tr.nu, float(tr["err"][-1])
(3, 2, 1, 0.1)
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from robodyn.errors import InputError, NonFiniteError, RobodynError

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["Trajectory"]

_FORMAT = "robodyn.trajectory/1"


def _jsonable(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, dict):
        return {str(k): _jsonable(w) for k, w in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(w) for w in v]
    if v is None or isinstance(v, bool | int | float | str):
        return v
    return repr(v)


def _real(a, name: str) -> np.ndarray:
    """``a`` as a float64 array; InputError for text, objects and complex numbers."""
    if np.iscomplexobj(a):
        raise InputError(f"trajectory {name} must be real, got complex values")
    try:
        return np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"trajectory {name} must be numeric: {exc}") from exc


def _read_npz(path: Path) -> dict[str, np.ndarray]:
    """The arrays of an .npz file, each header checked against its stored size before any
    array is allocated (a corrupt header cannot ask for more memory than the file holds)."""
    out = {}
    with zipfile.ZipFile(path) as zf:
        for info in zf.infolist():
            if not info.filename.endswith(".npy"):
                continue
            key = info.filename[:-4]
            with zf.open(info) as fh:
                version = np.lib.format.read_magic(fh)
                if version == (1, 0):
                    shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
                elif version == (2, 0):
                    shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
                else:
                    raise InputError(f"array {key!r} has an unsupported .npy format "
                                     f"version {version}")
                if dtype.hasobject:
                    raise InputError(f"array {key!r} holds Python objects (refused)")
                need = int(np.prod(shape, dtype=object)) * dtype.itemsize
                if need > info.file_size:
                    raise InputError(f"array {key!r} claims shape {shape} ({need} bytes) but "
                                     f"only {info.file_size} bytes are stored")
            with zf.open(info) as fh:
                out[key] = np.lib.format.read_array(fh, allow_pickle=False)
    return out


@dataclass
class Trajectory:
    """Samples t (N,), x (N, nx), u (N, nu), ``signals`` {name: (N, ...)}, ``info`` dict."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    signals: dict[str, np.ndarray] = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        self.t = _real(self.t, "t").reshape(-1)
        n = self.t.shape[0]
        if not np.isfinite(self.t).all():
            raise NonFiniteError("trajectory time t contains NaN or infinity")
        back = np.flatnonzero(np.diff(self.t) < 0)
        if back.size:
            k = int(back[0])
            raise InputError(f"trajectory time t must be non-decreasing, but t[{k + 1}] = "
                             f"{self.t[k + 1]!r} < t[{k}] = {self.t[k]!r}")
        self.x = _real(self.x, "x")
        self.u = _real(self.u, "u")
        if self.u.ndim == 1 and self.u.shape[0] == n:
            self.u = self.u.reshape(n, 1)
        if self.x.shape[:1] != (n,) or self.u.shape[:1] != (n,):
            raise InputError(f"x and u must have {n} rows like t, got x {self.x.shape}, "
                             f"u {self.u.shape}")
        sig = {}
        for k, v in self.signals.items():
            a = np.asarray(v)
            if a.shape[:1] != (n,):
                raise InputError(f"signal {k!r} must have {n} rows like t, got {a.shape}")
            sig[str(k)] = a
        self.signals = sig
        self.info = dict(self.info)

    # -- access -------------------------------------------------------------
    def __len__(self) -> int:
        return self.t.shape[0]

    def __getitem__(self, name: str) -> np.ndarray:
        """A signal by name (also "t", "x", "u")."""
        if name in ("t", "x", "u"):
            return getattr(self, name)
        try:
            return self.signals[name]
        except KeyError:
            raise InputError(f"no signal {name!r}; this trajectory has "
                             f"{sorted(['t', 'x', 'u', *self.signals])}") from None

    @property
    def nx(self) -> int:
        return self.x.shape[-1] if self.x.ndim > 1 else 1

    @property
    def nu(self) -> int:
        return self.u.shape[-1] if self.u.ndim > 1 else 1

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self) else 0.0

    @property
    def wall_time(self) -> float | None:
        """Seconds of wall-clock time the run took (None when unknown)."""
        return self.info.get("wall_time")

    @property
    def real_time_factor(self) -> float | None:
        """Simulated seconds per wall-clock second (> 1: faster than real time)."""
        return self.info.get("real_time_factor")

    def final(self) -> np.ndarray:
        """The last state."""
        return self.x[-1]

    def sample(self, t: float) -> np.ndarray:
        """The state at the last sample with time ≤ t (zero-order hold; no interpolation,
        which would leave the manifold).

        >>> import numpy as np
        >>> Trajectory([0.0, 1.0], [[0.0], [5.0]], [[0.0], [0.0]]).sample(0.7)
        array([0.])
        """
        k = int(np.searchsorted(self.t, t, side="right")) - 1
        return self.x[max(k, 0)]

    def __repr__(self) -> str:
        rtf = self.real_time_factor
        extra = f", real-time factor {rtf:.3g}" if rtf else ""
        return (f"<Trajectory: {len(self)} samples over {self.duration:.6g} s, nx={self.nx}, "
                f"nu={self.nu}, signals={sorted(self.signals)}{extra}>")

    # -- files ----------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write to ``path``: ``.npz`` (numpy, default) or ``.parquet`` (needs pyarrow).

        >>> import numpy as np, tempfile, pathlib
        >>> tr = Trajectory([0.0, 0.1], np.eye(2), np.zeros((2, 1)), info={"dt": 0.1})
        >>> p = tr.save(pathlib.Path(tempfile.mkdtemp()) / "run.npz")
        >>> back = Trajectory.load(p)
        >>> bool(np.array_equal(back.x, tr.x)), back.info["dt"]
        (True, 0.1)
        """
        path = Path(path)
        if path.suffix == ".parquet":
            self._save_parquet(path)
            return path
        if path.suffix != ".npz":
            path = path.with_suffix(path.suffix + ".npz") if path.suffix else \
                path.with_suffix(".npz")
        arrays = {"t": self.t, "x": self.x, "u": self.u}
        for k, v in self.signals.items():
            arrays[f"signal:{k}"] = v
        meta = {"format": _FORMAT, "info": _jsonable(self.info)}
        arrays["__meta__"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
        with open(path, "wb") as fh:
            np.savez_compressed(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> Trajectory:
        """Read a file written by :meth:`save` (.npz or .parquet).

        A missing, unreadable, corrupt or inconsistent file (NaN or decreasing times,
        rows that disagree) raises :class:`~robodyn.errors.InputError` naming it.
        """
        path = Path(path)
        where = os.fspath(path)
        if not path.is_file():
            raise InputError(f"trajectory file not found (or not a file): {where!r}")
        try:
            if path.suffix == ".parquet":
                return cls._load_parquet(path)
            z = _read_npz(path)
            if not {"t", "x", "u"} <= set(z):
                raise InputError("not a robodyn trajectory (needs arrays t, x, u)")
            meta = json.loads(bytes(z["__meta__"]).decode()) if "__meta__" in z else {}
            if not isinstance(meta, dict) or not isinstance(meta.get("info", {}), dict):
                raise InputError("its __meta__ entry is not a JSON object with an info dict")
            sig = {k.split(":", 1)[1]: z[k] for k in z if k.startswith("signal:")}
            return cls(z["t"], z["x"], z["u"], sig, meta.get("info", {}))
        except ImportError:
            raise
        except RobodynError as exc:
            raise type(exc)(f"trajectory file {where!r}: {exc}") from exc
        except Exception as exc:  # zip, zlib, EOF, JSON, memory, arrow: all mean "corrupt"
            raise InputError(f"cannot read trajectory file {where!r}: "
                             f"{type(exc).__name__}: {exc}") from exc

    def _columns(self) -> dict[str, np.ndarray]:
        cols = {"t": self.t}
        for name, a in (("x", self.x), ("u", self.u), *self.signals.items()):
            a2 = a.reshape(len(self), -1)
            if a.ndim == 1:
                cols[name] = a
            else:
                for j in range(a2.shape[1]):
                    cols[f"{name}[{j}]"] = a2[:, j]
        return cols

    def to_pandas(self) -> pd.DataFrame:
        """A :class:`pandas.DataFrame` indexed by t, one column per state, input and
        signal entry ("x[0]", "u[1]", "err"); ``df.attrs`` holds ``info``.

        >>> import numpy as np
        >>> df = Trajectory([0.0, 1.0], np.zeros((2, 2)), np.zeros((2, 1))).to_pandas()
        >>> list(df.columns)
        ['x[0]', 'x[1]', 'u[0]']
        """
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from exc
        cols = self._columns()
        t = cols.pop("t")
        df = pd.DataFrame(cols, index=pd.Index(t, name="t"))
        df.attrs.update(_jsonable(self.info))
        return df

    def _save_parquet(self, path: Path) -> None:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError as exc:
            raise ImportError("saving .parquet needs pyarrow: pip install pyarrow "
                              "(or save as .npz)") from exc
        shapes = {k: list(v.shape[1:]) for k, v in
                  (("x", self.x), ("u", self.u), *self.signals.items())}
        meta = {"format": _FORMAT, "info": _jsonable(self.info), "shapes": shapes,
                "signals": list(self.signals)}
        table = pa.table(self._columns())
        table = table.replace_schema_metadata({b"robodyn": json.dumps(meta).encode()})
        pq.write_table(table, path)

    @classmethod
    def _load_parquet(cls, path: Path) -> Trajectory:
        try:
            import pyarrow.parquet as pq
        except ImportError as exc:
            raise ImportError("reading .parquet needs pyarrow: pip install pyarrow") from exc
        table = pq.read_table(path)
        meta = json.loads(table.schema.metadata[b"robodyn"].decode())
        cols = {n: table.column(n).to_numpy() for n in table.column_names}
        n = len(cols["t"])

        def get(name):
            shape = meta["shapes"][name]
            if name in cols:
                return cols[name]
            k = int(np.prod(shape)) if shape else 1
            a = np.stack([cols[f"{name}[{j}]"] for j in range(k)], axis=-1) if k else \
                np.zeros((n, 0))
            return a.reshape(n, *shape)

        sig = {k: get(k) for k in meta["signals"]}
        return cls(cols["t"], get("x"), get("u"), sig, meta["info"])
