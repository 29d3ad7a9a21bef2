"""Trajectory.load on missing, corrupt and inconsistent files (issue 19, findings 1 and 2)."""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest

from robodyn.errors import InputError, NonFiniteError
from robodyn.sim.trajectory import Trajectory


def _good(tmp_path):
    return Trajectory([0.0, 0.1, 0.2], np.zeros((3, 2)), np.zeros((3, 1))).save(
        tmp_path / "good.npz")


def _assert_names_file(exc_info, path):
    assert str(path) in str(exc_info.value)


def test_missing_file_and_directory(tmp_path):
    for p in (tmp_path / "nope.npz", tmp_path):
        with pytest.raises(InputError) as e:
            Trajectory.load(p)
        _assert_names_file(e, p)


def test_empty_and_garbage_files(tmp_path):
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"this is not a zip file at all" * 10)
    for p in (empty, junk):
        with pytest.raises(InputError) as e:
            Trajectory.load(p)
        _assert_names_file(e, p)


def test_corrupt_compressed_stream(tmp_path):
    good = _good(tmp_path).read_bytes()
    with zipfile.ZipFile(io.BytesIO(good)) as zf:
        info = zf.getinfo("x.npy")
        start = info.header_offset + 30 + len(info.filename) + len(info.extra)
    bad = bytearray(good)
    for k in range(start, start + info.compress_size):  # scramble the deflate stream
        bad[k] ^= 0x5A
    p = tmp_path / "bad_zlib.npz"
    p.write_bytes(bytes(bad))
    with pytest.raises(InputError) as e:
        Trajectory.load(p)
    _assert_names_file(e, p)


def test_truncated_file(tmp_path):
    good = _good(tmp_path).read_bytes()
    p = tmp_path / "cut.npz"
    p.write_bytes(good[: len(good) // 2])
    with pytest.raises(InputError):
        Trajectory.load(p)


def test_pickled_object_array_refused(tmp_path):
    p = tmp_path / "obj.npz"
    np.savez(p, t=np.array([0.0, 1.0]), x=np.array([{"a": 1}, None], dtype=object),
             u=np.zeros((2, 1)))
    with pytest.raises(InputError, match="objects"):
        Trajectory.load(p)


def test_header_claiming_huge_array_is_refused_before_allocation(tmp_path):
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buf, {"descr": "<f8", "fortran_order": False, "shape": (100_000_000_000,)})
    buf.write(np.zeros(3).tobytes())
    p = tmp_path / "huge.npz"
    with zipfile.ZipFile(p, "w") as zf:
        zf.writestr("t.npy", buf.getvalue())
        zf.writestr("x.npy", _npy(np.zeros((3, 2))))
        zf.writestr("u.npy", _npy(np.zeros((3, 1))))
    with pytest.raises(InputError, match="claims shape"):
        Trajectory.load(p)


def _npy(a):
    b = io.BytesIO()
    np.save(b, a)
    return b.getvalue()


def test_missing_arrays(tmp_path):
    p = tmp_path / "partial.npz"
    np.savez(p, t=np.zeros(2))
    with pytest.raises(InputError, match="t, x, u"):
        Trajectory.load(p)


def test_nan_time_axis(tmp_path):
    p = tmp_path / "nan.npz"
    np.savez(p, t=[0.0, np.nan, 0.2], x=np.zeros((3, 2)), u=np.zeros((3, 1)))
    with pytest.raises(NonFiniteError) as e:
        Trajectory.load(p)
    _assert_names_file(e, p)


def test_decreasing_time_axis(tmp_path):
    p = tmp_path / "back.npz"
    np.savez(p, t=[1, 0.5, 0], x=np.zeros((3, 2)), u=np.zeros((3, 1)))
    with pytest.raises(InputError, match="non-decreasing"):
        Trajectory.load(p)


def test_string_time_axis(tmp_path):
    p = tmp_path / "text.npz"
    np.savez(p, t=np.array(["a", "b"]), x=np.zeros((2, 2)), u=np.zeros((2, 1)))
    with pytest.raises(InputError, match="numeric"):
        Trajectory.load(p)


def test_bad_meta(tmp_path):
    p = tmp_path / "meta.npz"
    np.savez(p, t=np.zeros(1), x=np.zeros((1, 1)), u=np.zeros((1, 1)),
             __meta__=np.frombuffer(b"{not json", dtype=np.uint8))
    with pytest.raises(InputError):
        Trajectory.load(p)


def test_constructor_refuses_complex_and_text():
    with pytest.raises(InputError, match="real"):
        Trajectory([0.0, 1.0], np.zeros((2, 1)) + 1j, np.zeros((2, 1)))
    with pytest.raises(InputError, match="numeric"):
        Trajectory(["a", "b"], np.zeros((2, 1)), np.zeros((2, 1)))


def test_good_file_still_round_trips(tmp_path):
    tr = Trajectory([0.0, 0.1, 0.1, 0.3], np.arange(8.0).reshape(4, 2), np.ones((4, 1)),
                    {"e": np.arange(4.0)}, {"dt": 0.1})
    back = Trajectory.load(tr.save(tmp_path / "ok.npz"))
    assert np.array_equal(back.t, tr.t) and np.array_equal(back.x, tr.x)
    assert np.array_equal(back["e"], tr["e"]) and back.info == {"dt": 0.1}


def test_corrupt_parquet(tmp_path):
    pytest.importorskip("pyarrow")
    p = tmp_path / "junk.parquet"
    p.write_bytes(b"PAR1 not really parquet")
    with pytest.raises(InputError) as e:
        Trajectory.load(p)
    _assert_names_file(e, p)
