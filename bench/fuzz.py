"""Fuzz the API, the readers, the catalog, the video analysis and the command line (issue 13).

    python3 bench/fuzz.py --inputs 10000 --seed 0 --workers 2 --out /tmp/fuzz
    python3 bench/fuzz.py --inputs 200 --out /tmp/fuzz-quick           # a quick check
    python3 bench/fuzz.py --repro api:57 --seed 0                       # one input, here, traceback

Targets (each a generator of hostile or random inputs drawn from
``numpy.random.default_rng([seed, target, index])``: the same ``--seed`` gives the same inputs):

* ``api``: :func:`motionforms.analyze` with random and hostile arrays (shapes, dtypes, NaN/inf,
  huge and tiny values, repeated points, lists, ragged lists, strings) and keyword values;
* ``random_matches``: pure uniform random matches, 16 to 4000 px a side, 8 to 2000 matches: the
  share of them "ok" with a selected form (a false "ok") is measured;
* ``readers``: hostile files (CSV, .npy, images) for ``read_matches``, ``read_image`` and
  ``analyze_images``;
* ``video``: tiny AVI/MP4 clips (written by OpenCV), truncated, patched to claim 2^31-1 frames,
  empty, junk, for ``analyze_video``;
* ``catalog``: label strings from the label grammar (and beyond) for ``parse_set`` and
  ``catalog.case``, form ids for ``catalog.form``;
* ``cli``: argument lists for ``python3 -m motionforms.cli`` (in a subprocess), with the files of
  the other generators: exit code 0, 1 or 2, no traceback, one error line, JSON with ``--json``.

Outcomes of an input: ``result``, ``expected_error`` (a :class:`motionforms.errors.
MotionformsError`; for the CLI exit 1 or 2 with one error line), ``crash`` (any other
exception, a broken invariant, a dead worker; for the CLI a traceback, another exit code, 3
for an internal error included, or more than one error line), ``hang`` (over the
per-input timeout), ``memory`` (peak RSS over ``--memory-limit``, or a MemoryError), and
``false_ok`` (random matches "ok" with a form).

The inputs run in worker processes (``spawn``), many each; the parent polls each worker's
``/proc/PID/status`` (VmRSS) and kills and restarts it past the timeout or the memory limit.
``RLIMIT_AS`` (``--address-space``, default 8 GiB) is a backstop in the workers and the CLI's
processes. An input's peak memory is the worker's VmHWM after ``/proc/self/clear_refs`` reset it
(the CLI's: its process's ``ru_maxrss``). Every 20th input (every 10th of the CLI's) is run
again in another process and its output (``Analysis.to_dict()`` as sorted JSON, the CLI's exit
code, stdout and error line) compared byte for byte.

Writes ``summary.json`` and ``summary.md`` in ``--out``, a reproducer per crash group in
``--out/crashes/`` (``python3 OUT/crashes/NAME.py`` reruns it here, with its traceback), the
workers' stdout and stderr (OpenCV's and libjpeg's chatter) in ``--out/logs/``.
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import dataclasses
import json
import multiprocessing as mp
import os
import re
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
import zlib
from fractions import Fraction
from multiprocessing.connection import wait as mp_wait
from pathlib import Path

import numpy as np
from common import SCENES, code_version

from motionforms.cases.families import FAMILIES, FAMILY_ORDER

TARGETS = ("api", "random_matches", "readers", "catalog", "video", "cli")
TARGET_ID = {t: i for i, t in enumerate(TARGETS)}
#: the share of --inputs each target gets (10 000: 3000, 1500, 2500, 2000, 500, 500)
SHARES = {
    "api": 0.30,
    "random_matches": 0.15,
    "readers": 0.25,
    "catalog": 0.20,
    "video": 0.05,
    "cli": 0.05,
}
TIMEOUTS = {
    "api": 60.0,
    "random_matches": 60.0,
    "video": 60.0,
    "cli": 60.0,
    "readers": 20.0,
    "catalog": 20.0,
}
REPEAT_EVERY = {"cli": 10}  # others: every 20th
MAX_ARG = 32 * 4096  # Linux's MAX_ARG_STRLEN
GIB = 1 << 30
BENCH = Path(__file__).resolve().parent


def _repeat_every(target: str) -> int:
    return REPEAT_EVERY.get(target, 20)


# ------------------------------------------------------------------------------- helpers


def _weighted(rng, table: dict):
    keys = list(table)
    w = np.array([table[k] for k in keys], float)
    return keys[int(rng.choice(len(keys), p=w / w.sum()))]


def _pick(rng, items):
    return items[int(rng.integers(len(items)))]


def _loguniform(rng, lo, hi) -> float:
    return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))


def _short(obj, n=160) -> str:
    try:
        r = repr(obj)
    except Exception as exc:  # pragma: no cover - a repr that fails
        r = f"<repr failed: {type(exc).__name__}>"
    return r if len(r) <= n else r[: n - 20] + f"...<{len(r)} chars>"


class _Opaque:
    """An object of no numeric meaning, with a stable repr (messages stay reproducible)."""

    def __repr__(self):
        return "<opaque>"


def _hostile_scalar(rng):
    return _pick(
        rng,
        [
            0,
            -1,
            -0.0,
            float("nan"),
            float("inf"),
            -float("inf"),
            1e-300,
            5e-324,
            1e300,
            1.7976931348623157e308,
            10**400,
            2**63,
            2**64,
            -(2**63),
            True,
            False,
            None,
            "1",
            "",
            "nan",
            [1.0],
            (1.0,),
            np.float32(2.5),
            np.float16(1),
            np.int64(3),
            np.uint64(2**64 - 1),
            np.float64("nan"),
            complex(1, 0),
            np.array(2.0),
            np.array([2.0]),
            b"1",
            _Opaque(),
            Fraction(1, 3),
            np.longdouble(2),
            np.bool_(True),
        ],
    )


def _vmrss_kb(pid: int, key: str = "VmRSS") -> int:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return 0


def _reset_hwm() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _parse_size(text: str) -> int:
    m = re.fullmatch(r"\s*([0-9.]+)\s*([kmgt]?)(i?b)?\s*", str(text).lower())
    if not m:
        raise argparse.ArgumentTypeError(f"not a size: {text!r} (e.g. 2G, 2048M, 0)")
    mult = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30, "t": 1 << 40}[m.group(2)]
    return int(float(m.group(1)) * mult)


def _location(tb) -> tuple[str, str]:
    """(the deepest frame in motionforms, or the last frame; the last frame), as
    ``path:line in function`` with the path from ``motionforms/`` or the last three parts."""
    frames = traceback.extract_tb(tb)
    if not frames:
        return "?", "?"

    def fmt(fr):
        p = fr.filename.replace("\\", "/")
        i = p.rfind("/motionforms/")
        short = p[i + 1 :] if i >= 0 else "/".join(p.split("/")[-3:])
        return f"{short}:{fr.lineno} in {fr.name}"

    ours = [f for f in frames if "/motionforms/" in f.filename.replace("\\", "/")]
    if not ours:  # raised on entering the API (e.g. by functools' cache): name the call
        calls = [f for f in frames if f.filename == __file__ or f.filename.endswith("fuzz.py")]
        if calls:
            return f"{(calls[-1].line or '?').strip()[:80]} (on the call)", fmt(frames[-1])
    return fmt(ours[-1] if ours else frames[-1]), fmt(frames[-1])


# ----------------------------------------------------------------------- files: images


def _png(
    w: int, h: int, *, colour: int = 0, depth: int = 8, data: bytes | None = None, rows: bool = True
) -> bytes:
    """A PNG of ``w`` x ``h`` (IHDR as given); ``data`` the compressed IDAT (default: zero rows,
    compressed as a stream, so an 8000 x 8000 image is a 60 kB file)."""

    def chunk(t: bytes, d: bytes) -> bytes:
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w & 0xFFFFFFFF, h & 0xFFFFFFFF, depth, colour, 0, 0, 0)
    if data is None:
        data = b""
        if rows:
            channels = {0: 1, 2: 3, 4: 2, 6: 4}.get(colour, 1)
            row = b"\0" * (1 + w * channels * max(depth // 8, 1))
            c = zlib.compressobj(9)
            parts = [c.compress(row) for _ in range(h)]
            data = b"".join(parts) + c.flush()
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", data) + chunk(b"IEND", b"")


_PNG_CACHE: dict = {}


def _bomb_png(w: int, h: int) -> bytes:
    if (w, h) not in _PNG_CACHE:
        _PNG_CACHE[(w, h)] = _png(w, h)
    return _PNG_CACHE[(w, h)]


def _texture(rng, h: int, w: int, colour: bool = False) -> np.ndarray:
    import cv2

    a = rng.uniform(0, 255, (h, w)).astype(np.uint8)
    if min(h, w) >= 8:
        a = cv2.GaussianBlur(a, (0, 0), 1.5)
        a = cv2.normalize(a, None, 0, 255, cv2.NORM_MINMAX)
    if colour:
        a = np.dstack([a, np.roll(a, 1, 0), np.roll(a, 1, 1)])
    return np.ascontiguousarray(a)


def _encode(img: np.ndarray, ext: str) -> bytes:
    import cv2

    ok, buf = cv2.imencode(ext, img)
    if not ok:  # pragma: no cover
        raise RuntimeError(f"cv2.imencode({ext}) failed")
    return buf.tobytes()


def _image_pair(rng, d: Path, pair_weight: float = 30) -> tuple[str, str, str]:
    """Two image files (paths) and what they are: most a textured scene and a shifted view of
    it, the rest hostile (truncated, huge headers, decompression bombs, 1x1, junk, paths)."""
    kind = _weighted(
        rng,
        {
            "pair": pair_weight,
            "one_pixel": 6,
            "tiny": 6,
            "truncated_png": 6,
            "truncated_jpg": 6,
            "png_header_over_limit": 4,
            "png_header_large": 2,
            "bomb_8000": 2,
            "zero_size_png": 2,
            "junk": 4,
            "csv_named_png": 2,
            "empty": 2,
            "missing": 2,
            "directory": 2,
            "long_path": 2,
            "different_sizes": 4,
            "sixteen_bit": 3,
            "flat": 3,
            "bitflip": 4,
        },
    )
    ext = _pick(rng, [".png", ".jpg", ".bmp", ".tiff", ".webp"])
    p1, p2 = d / f"a{ext}", d / f"b{ext}"
    w, h = int(rng.integers(24, 200)), int(rng.integers(24, 200))
    base = _texture(rng, h + 16, w + 16, colour=bool(rng.random() < 0.3))
    dx, dy = int(rng.integers(0, 9)), int(rng.integers(0, 9))
    a, b = base[:h, :w], base[dy : dy + h, dx : dx + w]
    if kind in ("pair", "bitflip"):
        p1.write_bytes(_encode(a, ext))
        data = bytearray(_encode(b, ext))
        if kind == "bitflip":
            for _ in range(int(rng.integers(1, 20))):
                i = int(rng.integers(min(len(data), 64), len(data))) if len(data) > 64 else 0
                data[i] ^= 1 << int(rng.integers(8))
        p2.write_bytes(bytes(data))
    elif kind == "one_pixel":
        p1, p2 = d / "a.png", d / "b.png"
        p1.write_bytes(_encode(np.full((1, 1), 128, np.uint8), ".png"))
        p2.write_bytes(p1.read_bytes())
    elif kind == "tiny":
        s = (int(rng.integers(1, 8)), int(rng.integers(1, 8)))
        p1.write_bytes(_encode(rng.integers(0, 255, s, dtype=np.uint8), ext))
        p2.write_bytes(_encode(rng.integers(0, 255, s, dtype=np.uint8), ext))
    elif kind in ("truncated_png", "truncated_jpg"):
        e = ".png" if kind == "truncated_png" else ".jpg"
        p1, p2 = d / f"a{e}", d / f"b{e}"
        p1.write_bytes(_encode(a, e))
        data = _encode(b, e)
        p2.write_bytes(data[: int(rng.integers(1, max(len(data) - 1, 2)))])
    elif kind in ("png_header_over_limit", "png_header_large", "zero_size_png"):
        p1, p2 = d / "a.png", d / "b.png"
        p1.write_bytes(_encode(a, ".png"))
        dims = {
            "png_header_over_limit": (100_000, 100_000),
            "png_header_large": (30_000, 30_000),
            "zero_size_png": (0, int(rng.integers(0, 5))),
        }[kind]
        p2.write_bytes(_png(*dims, rows=False))
    elif kind == "bomb_8000":
        p1, p2 = d / "a.png", d / "b.png"
        p1.write_bytes(_bomb_png(8000, 8000))
        p2.write_bytes(p1.read_bytes())
    elif kind == "junk":
        p1.write_bytes(_encode(a, ext))
        p2.write_bytes(
            (b"\x89PNG\r\n\x1a\n" if rng.random() < 0.5 else b"")
            + rng.bytes(int(rng.integers(1, 4000)))
        )
    elif kind == "csv_named_png":
        p1.write_bytes(_encode(a, ext))
        p2.write_text("x1,y1,x2,y2\n1,2,3,4\n")
    elif kind == "empty":
        p1.write_bytes(_encode(a, ext))
        p2.write_bytes(b"")
    elif kind == "missing":
        p1.write_bytes(_encode(a, ext))
    elif kind == "directory":
        p1.write_bytes(_encode(a, ext))
        p2.mkdir()
    elif kind == "long_path":
        p1.write_bytes(_encode(a, ext))
        p2 = d / ("x" * int(rng.integers(256, 400)) + ext)
    elif kind == "different_sizes":
        p1.write_bytes(_encode(a, ext))
        p2.write_bytes(_encode(np.ascontiguousarray(np.swapaxes(b, 0, 1)), ext))
    elif kind == "sixteen_bit":
        p1, p2 = d / "a.png", d / "b.png"
        p1.write_bytes(_encode(a.astype(np.uint16) * 257, ".png"))
        p2.write_bytes(_encode(b.astype(np.uint16) * 257, ".png"))
    elif kind == "flat":
        p1.write_bytes(_encode(np.full((h, w), 7, np.uint8), ext))
        p2.write_bytes(p1.read_bytes())
    return str(p1), str(p2), kind


# ---------------------------------------------------------------------- files: matches


def _npy(header: str, payload: bytes = b"", version: tuple[int, int] = (1, 0)) -> bytes:
    """A .npy file with the header as given (the dict's text), padded as numpy pads it."""
    magic = b"\x93NUMPY" + bytes(version)
    h = header.encode("latin1")
    size = 4 if version[0] >= 2 else 2
    pad = (-(len(magic) + size + len(h) + 1)) % 64
    h = h + b" " * pad + b"\n"
    return magic + struct.pack("<I" if size == 4 else "<H", len(h)) + h + payload


def _save(path: Path, a: np.ndarray, allow_pickle: bool = False) -> None:
    """np.save to exactly ``path`` (np.save adds '.npy' to a name such as 'm.NPY')."""
    with open(path, "wb") as f:
        np.save(f, a, allow_pickle=allow_pickle)


def _number_text(rng, v: float) -> str:
    style = _weighted(
        rng, {"repr": 10, "fixed": 4, "exp": 3, "int": 3, "spaces": 2, "hostile": 1.5}
    )
    if style == "repr":
        return repr(float(v))
    if style == "fixed":
        return f"{v:.3f}"
    if style == "exp":
        return f"{v:.6e}"
    if style == "int":
        return str(int(v))
    if style == "spaces":
        return f"  {v:.2f} "
    return _pick(
        rng,
        [
            "nan",
            "NaN",
            "inf",
            "-inf",
            "1e400",
            "-1e400",
            "1e-400",
            "0x1p3",
            "1_000",
            "١٢٣",
            "１２",
            "",
            " ",
            "zz",
            "1,5",
            '"1.5"',
            "9" * 400,
            "1e",
            "+-1",
            "1.2.3",
            "\u2212" + "1",
            "∞",
            "0" * 50 + "1",
        ],
    )


def _matches_file(rng, d: Path, valid_share: float = 0.3, size=None) -> tuple[str, str]:
    """A matches file (path) and what it is: a valid CSV or .npy of random or synthetic
    matches (``valid_share`` of them) in an image of ``size``, or a hostile one."""
    if rng.random() < valid_share:
        n = int(rng.integers(4, 300))
        if size is None:
            size = (int(rng.integers(32, 2000)), int(rng.integers(32, 2000)))
        x1 = rng.uniform(0, size, (n, 2))
        how = _pick(rng, ["shift", "random", "scene"])
        if how == "shift":
            x2 = x1 + rng.normal(0, 0.5, x1.shape) + rng.uniform(-20, 20, 2)
        elif how == "random":
            x2 = rng.uniform(0, size, (n, 2))
        else:
            from motionforms import synthetic

            try:
                s = synthetic.scene(
                    _pick(rng, _SCENES),
                    np.random.default_rng(int(rng.integers(2**32))),
                    n=max(n, 8),
                    image_size=(max(size[0], 64), max(size[1], 64)),
                )
                x1, x2 = s.x1, s.x2
            except ValueError:  # the scene generator's own limits: random matches instead
                how = "random"
                x2 = rng.uniform(0, size, (n, 2))
        if rng.random() < 0.5:
            p = d / "m.npy"
            _save(p, np.c_[x1, x2])
            return str(p), f"valid npy N={len(x1)} {how}"
        p = d / "m.csv"
        p.write_text(
            "x1,y1,x2,y2\n"
            + "".join(f"{a!r},{b!r},{c!r},{e!r}\n" for (a, b), (c, e) in zip(x1, x2))
        )
        return str(p), f"valid csv N={len(x1)} {how}"
    kind = _weighted(
        rng,
        {
            "csv": 30,
            "csv_huge_field": 3,
            "csv_many_columns": 2,
            "csv_binary": 4,
            "csv_latin1": 2,
            "csv_utf16": 2,
            "csv_nul": 2,
            "csv_many_rows": 2,
            "npy_dtype": 10,
            "npy_shape": 6,
            "npz_renamed": 3,
            "npy_crafted": 10,
            "npy_truncated": 3,
            "pickle_npy": 2,
            "text_named_npy": 2,
            "empty": 2,
            "missing": 2,
            "directory": 2,
            "long_path": 2,
            "fifo": 1,
            "whitespace": 2,
        },
    )
    ext = _weighted(rng, {".csv": 8, ".CSV": 1, ".txt": 1, "": 1})
    p = d / f"m{ext}"
    if kind == "csv":
        header = _pick(
            rng,
            [
                "x1,y1,x2,y2",
                "x1,y1,x2,y2",
                "X1, Y1, X2, Y2",
                "x1,y1,x2,y2,score",
                "y2,x2,y1,x1",
                "x1,y1,x2",
                "a,b,c,d",
                "",
                "\ufeffx1,y1,x2,y2",
                "x1;y1;x2;y2",
                '"x1","y1","x2","y2"',
                "x1,x1,y1,x2,y2",
                "x1,y1,x2,y2,",
                "#x1,y1,x2,y2",
                "x1,y1,,x2,y2",
            ],
        )
        cols = max(len(header.split(",")), 1)
        n = int(_pick(rng, [0, 1, 3, 4, 5, 8, 20, 100, 500]))
        lines = [header]
        for _ in range(n):
            k = cols if rng.random() > 0.05 else int(rng.integers(0, cols + 3))
            lines.append(",".join(_number_text(rng, rng.uniform(-50, 900)) for _ in range(k)))
        nl = _pick(rng, ["\n", "\r\n", "\r", "\n\n", "\u2028", "\x0c\n"])
        p.write_text(nl.join(lines) + nl, encoding="utf-8")
    elif kind == "csv_huge_field":
        big = "1" * int(rng.integers(131_073, 400_000))
        p.write_text(f"x1,y1,x2,y2\n{big},2,3,4\n" + "1,2,3,4\n" * 10)
    elif kind == "csv_many_columns":
        m = int(rng.integers(5, 20_000))
        p.write_text(
            "x1,y1,x2,y2,"
            + ",".join(f"c{i}" for i in range(m))
            + "\n"
            + ("1,2,3,4," + ",".join("0" for _ in range(m)) + "\n") * 5
        )
    elif kind == "csv_binary":
        p.write_bytes(
            (b"x1,y1,x2,y2\n" if rng.random() < 0.5 else b"")
            + rng.bytes(int(rng.integers(1, 5000)))
        )
    elif kind == "csv_latin1":
        p.write_bytes("x1,y1,x2,y2\n1,2,3,4\n5,6,7,\xe9\n".encode("latin-1"))
    elif kind == "csv_utf16":
        p.write_text("x1,y1,x2,y2\n" + "1,2,3,4\n" * 8, encoding="utf-16")
    elif kind == "csv_nul":
        p.write_bytes(b"x1,y1,x2,y2\n1,2,3,4\n1,\x002,3,4\n" + b"5,6,7,8\n" * 8)
    elif kind == "csv_many_rows":
        n = int(rng.integers(1000, 20_000))
        x = rng.uniform(0, 640, (n, 4))
        p.write_text("x1,y1,x2,y2\n" + "\n".join(",".join(f"{v:.2f}" for v in r) for r in x))
    elif kind == "whitespace":
        p.write_text(_pick(rng, [" ", "\n\n\n", "\t \n", "\ufeff", "\u2028"]))
    elif kind in (
        "npy_dtype",
        "npy_shape",
        "npz_renamed",
        "npy_crafted",
        "npy_truncated",
        "pickle_npy",
        "text_named_npy",
    ):
        p = d / _pick(rng, ["m.npy", "m.npy", "m.npy", "m.NPY"])
        n = int(rng.integers(0, 60))
        x = rng.uniform(0, 640, (n, 4))
        if kind == "npy_shape" and n == 0:
            n, x = 10, rng.uniform(0, 640, (10, 4))
        if kind == "npy_dtype":
            dt = _pick(
                rng,
                [
                    "f2",
                    "f4",
                    "f8",
                    "i1",
                    "u1",
                    "i8",
                    "u8",
                    "?",
                    "c8",
                    "c16",
                    "U8",
                    "S8",
                    "M8[s]",
                    "m8[s]",
                    "V8",
                    "O",
                    "<f8",
                    ">f8",
                    "g",
                ],
            )
            if dt == "O":
                a = x.astype(object)
            elif dt in ("M8[s]", "m8[s]"):
                a = x.astype(np.int64).astype(dt)
            elif dt == "V8":
                a = np.zeros((n, 4), "V8")
            else:
                with np.errstate(all="ignore"):
                    a = (x * (1e10 if rng.random() < 0.2 else 1)).astype(dt)
            if rng.random() < 0.3 and n:
                a = a.astype(float) if a.dtype.kind in "iub" else a
                if a.dtype.kind == "f":
                    a[int(rng.integers(n)), int(rng.integers(4))] = _pick(
                        rng, [np.nan, np.inf, -np.inf, 1e308]
                    )
            try:
                _save(p, a, allow_pickle=True)
            except (ValueError, TypeError):
                _save(p, x)
        elif kind == "npy_shape":
            shape = _pick(
                rng,
                [(n, 3), (n, 5), (4,), (), (n, 4, 1), (0, 4), (4, n), (1, 4), (n, 2, 2), (n, 0)],
            )
            a = np.resize(x, shape) if np.prod(shape) else np.zeros(shape)
            if rng.random() < 0.3 and a.ndim == 2:
                a = np.asfortranarray(a)
            _save(p, a)
        elif kind == "npz_renamed":
            tmp = d / "z.npz"
            (np.savez_compressed if rng.random() < 0.5 else np.savez)(tmp, x, other=x[:2])
            tmp.rename(p)
        elif kind == "npy_crafted":
            shape = _pick(
                rng,
                [
                    "(1000000000000, 4)",
                    "(4611686018427387904, 4)",
                    "(-1, 4)",
                    "(100000000, 4)",
                    "(10**30, 4)",
                    "(5, 4)",
                    "(4, 1000000000000)",
                    "(99999999999999999999999, 4)",
                    "('a', 4)",
                    "(5.5, 4)",
                    "[5, 4]",
                    "(5, 4, 0)",
                    "()",
                ],
            )
            descr = _pick(
                rng,
                [
                    "'<f8'",
                    "'<f8'",
                    "'|O'",
                    "'<c16'",
                    "'<U10'",
                    "'|b1'",
                    "'<M8[s]'",
                    "'|V16'",
                    "'>f8'",
                    "[('a', '<f8')]",
                    "'<f16'",
                    "'xyz'",
                    "'<f8', 'extra': 1",
                ],
            )
            order = _pick(rng, ["False", "False", "True", "'yes'"])
            header = _pick(
                rng,
                [
                    f"{{'descr': {descr}, 'fortran_order': {order}, 'shape': {shape}, }}",
                    f"{{'descr': {descr}, 'fortran_order': {order}, 'shape': {shape}, }}",
                    "{",
                    "{'descr': '<f8'}",
                    "not a dict",
                    "{'descr': '<f8', 'fortran_order': False, 'shape': (5, 4), '__class__': 1}",
                ],
            )
            version = _pick(rng, [(1, 0), (1, 0), (2, 0), (3, 0), (9, 9)])
            payload = rng.bytes(int(_pick(rng, [0, 8, 160, 1000])))
            p.write_bytes(_npy(header, payload, version))
        elif kind == "npy_truncated":
            _save(p, x if n else rng.uniform(0, 640, (30, 4)))
            data = p.read_bytes()
            p.write_bytes(data[: int(rng.integers(1, len(data)))])
        elif kind == "pickle_npy":
            import pickle

            p.write_bytes(pickle.dumps({"x": [1, 2, 3]}))
        else:
            p.write_text("x1,y1,x2,y2\n1,2,3,4\n")
    elif kind == "empty":
        p.write_bytes(b"")
    elif kind == "missing":
        pass
    elif kind == "directory":
        p.mkdir()
    elif kind == "long_path":
        p = d / ("m" * int(rng.integers(256, 400)) + ".csv")
    elif kind == "fifo":
        os.mkfifo(p)
    return str(p), kind


# ------------------------------------------------------------------------ files: video


def _write_clip(path: Path, rng, frames: int, size: tuple[int, int], fourcc: str) -> bool:
    import cv2

    w, h = size
    vw = cv2.VideoWriter(
        str(path), cv2.VideoWriter_fourcc(*fourcc), float(_pick(rng, [5, 10, 25, 30])), (w, h)
    )
    if not vw.isOpened():
        return False
    base = _texture(rng, h + 80, w + 80)
    vx, vy = rng.uniform(-3, 3, 2)
    for i in range(frames):
        x0, y0 = int(round(40 + vx * i)), int(round(40 + vy * i))
        x0, y0 = min(max(x0, 0), 80), min(max(y0, 0), 80)
        f = np.ascontiguousarray(base[y0 : y0 + h, x0 : x0 + w])
        vw.write(cv2.cvtColor(f, cv2.COLOR_GRAY2BGR))
    vw.release()
    return path.exists()


def _patch_avi_frames(data: bytes, frames: int) -> bytes:
    """The AVI's main header (avih) and its streams' headers (strh) claiming ``frames``."""
    b = bytearray(data)
    i = b.find(b"avih")
    if i >= 0 and i + 28 <= len(b):
        b[i + 24 : i + 28] = struct.pack("<I", frames)
    j = b.find(b"strh")
    while 0 <= j and j + 44 <= len(b):
        b[j + 40 : j + 44] = struct.pack("<I", frames)
        j = b.find(b"strh", j + 4)
    return bytes(b)


def _video_file(rng, d: Path) -> tuple[str, str]:
    """A video file (path) and what it is."""
    fmt = _weighted(rng, {"avi": 3, "mp4": 1})
    fourcc, ext = ("MJPG", ".avi") if fmt == "avi" else ("mp4v", ".mp4")
    kind = _weighted(
        rng,
        {
            "clip": 40,
            "truncated": 10,
            "claims_2g_frames": 8,
            "bitflip": 8,
            "zero_length": 4,
            "junk": 4,
            "png_named_video": 3,
            "csv_named_video": 2,
            "directory": 2,
            "missing": 2,
            "long_path": 2,
            "one_frame": 4,
            "no_frames": 3,
            "tiny_frames": 4,
        },
    )
    if kind == "claims_2g_frames":
        fourcc, ext = "MJPG", ".avi"
    p = d / f"v{ext}"
    frames = int(rng.integers(2, 13))
    size = (int(rng.integers(8, 41)) * 4, int(rng.integers(6, 31)) * 4)
    if kind == "one_frame":
        frames = 1
    elif kind == "no_frames":
        frames = 0
    elif kind == "tiny_frames":
        # mp4v only: OpenCV's MJPG writer corrupts its heap on 4x4 or 2x8 frames (an abort
        # later in the process that wrote them, not in the reader under test)
        size = (_pick(rng, [2, 4, 8]), _pick(rng, [2, 4, 8]))
        fourcc, ext = "mp4v", ".mp4"
        p = d / f"v{ext}"
    if kind in (
        "clip",
        "truncated",
        "claims_2g_frames",
        "bitflip",
        "one_frame",
        "no_frames",
        "tiny_frames",
    ):
        if not _write_clip(p, rng, frames, size, fourcc):
            return str(p), f"{kind} (the writer did not open)"
        data = p.read_bytes()
        if kind == "truncated":
            p.write_bytes(data[: int(rng.integers(1, max(len(data), 2)))])
        elif kind == "claims_2g_frames":
            p.write_bytes(_patch_avi_frames(data, 2**31 - 1))
        elif kind == "bitflip":
            b = bytearray(data)
            for _ in range(int(rng.integers(1, 30))):
                b[int(rng.integers(len(b)))] ^= 1 << int(rng.integers(8))
            p.write_bytes(bytes(b))
        return str(p), f"{kind} {fourcc} {frames} frames {size[0]}x{size[1]}"
    if kind == "zero_length":
        p.write_bytes(b"")
    elif kind == "junk":
        p.write_bytes(
            (b"RIFF" if rng.random() < 0.5 else b"") + rng.bytes(int(rng.integers(1, 9000)))
        )
    elif kind == "png_named_video":
        p.write_bytes(_encode(_texture(rng, 32, 32), ".png"))
    elif kind == "csv_named_video":
        p.write_text("x1,y1,x2,y2\n1,2,3,4\n")
    elif kind == "directory":
        p.mkdir()
    elif kind == "long_path":
        p = d / ("v" * int(rng.integers(256, 400)) + ext)
    return str(p), kind


# ---------------------------------------------------------------------------- labels


#: each family's largest atomic number (the tables' t13, a null translation, with them)
_FAMILY_RANGES = {f: max(a.number for a in FAMILIES[f].atoms) for f in FAMILY_ORDER} | {"t": 13}
_ORDER = "".join(FAMILY_ORDER)
_F_TABLE = "gfsctRuZa"
_H_TABLE = "pgfsbBcTtRuZa"
_ODD_DIGITS = ["²", "١", "٣", "𝟙", "１", "߁", "৩", "⁵", "₂", "Ⅻ", "½", "0", "00", "-1", "+1"]
_LABEL_CHARS = list(_ORDER) + list("0123456789[]-;,⊕+| ()xX\t\n") + ["⊕", "×", "é", "\u200b"]


def _atom(rng, letter: str, wild: bool = True) -> str:
    top = _FAMILY_RANGES.get(letter, 3)
    if not wild:
        return f"{letter}{int(rng.integers(1, top + 1))}"
    style = _weighted(rng, {"valid": 40, "over": 1, "brackets": 3, "huge": 0.5, "odd": 0.7})
    if style == "valid":
        return f"{letter}{int(rng.integers(1, top + 1))}"
    if style == "over":
        return f"{letter}{int(rng.integers(top + 1, top + 100))}"
    if style == "huge":
        return letter + "9" * int(rng.integers(19, 5000))
    if style == "odd":
        return letter + _pick(rng, _ODD_DIGITS)
    items = []
    for _ in range(int(rng.integers(0, 4))):
        a = int(rng.integers(0, top + 3))
        if rng.random() < 0.4:
            b = _pick(rng, [a + int(rng.integers(0, 4)), a - 1, 10**9, 10**19, 10**30])
            items.append(f"{a}-{b}")
        else:
            items.append(str(a))
    sep = _pick(rng, [";", ",", "; ", " , "])
    body = sep.join(items)
    if rng.random() < 0.1:
        body = _pick(rng, ["", " ", "-", "1-", "-3", "a", "[1]", "1--2", "1-2-3", "²", "1;;2"])
    return f"{letter}[{body}]"


def _label(rng) -> object:
    kind = _weighted(
        rng,
        {
            "complete": 25,
            "f_table": 12,
            "h_table": 10,
            "mutated": 15,
            "union": 8,
            "random_text": 10,
            "long": 2,
            "huge_number": 3,
            "ranges": 6,
            "whitespace": 2,
            "not_a_string": 2,
            "odd_digits": 3,
            "known": 4,
        },
    )
    if kind == "known":
        return _pick(
            rng,
            [
                "p3g1f1s1b1B1c1R2r1a2u4W3T2t4D3Z1",
                "g1f1s1c1t1R1u24Z3a2",
                "p3g1f1b1B1c2T1t13R2u9Z3a2",
                "g1f2s1c1t1R2u19Z3a2",
                "g1f1c1R2u[1-1000000000]",
                "u[²]",
                "u" + "9" * 4300,
                "g1f1c1R2u[1-10000000000000000000]",
            ],
        )
    if kind == "not_a_string":
        return _pick(rng, [None, 123, b"g1f1", ["g1f1"], 1.5, ("p3",), _Opaque()])
    if kind == "whitespace":
        return _pick(rng, ["", " ", "\t", "\n", "⊕", " ⊕ ", "+", "|", "||", "\u3000"])
    if kind == "random_text":
        n = int(rng.integers(0, 120))
        return "".join(_pick(rng, _LABEL_CHARS) for _ in range(n))
    if kind == "huge_number":
        return _pick(rng, list(_ORDER)) + "".join(
            str(int(rng.integers(10))) for _ in range(int(rng.integers(20, 6000)))
        )
    if kind == "odd_digits":
        letters = list(_F_TABLE)
        return "".join(
            f + (_pick(rng, _ODD_DIGITS) if rng.random() < 0.3 else str(int(rng.integers(1, 3))))
            for f in letters
        )
    families = {
        "complete": _ORDER,
        "f_table": _F_TABLE,
        "h_table": _H_TABLE,
        "mutated": _ORDER,
        "union": _F_TABLE,
        "long": _ORDER,
        "ranges": _ORDER,
    }[kind]
    letters = list(families)
    wild = rng.random() < 0.5
    if rng.random() < 0.2:
        rng.shuffle(letters)
    if wild and rng.random() < 0.3:
        letters = [x for x in letters if rng.random() > 0.2]
    if kind == "ranges":
        parts = [
            _atom(rng, f) if rng.random() < 0.5 else f"{f}[1-{_FAMILY_RANGES[f]}]" for f in letters
        ]
    else:
        parts = [_atom(rng, f, wild) for f in letters]
    if wild and rng.random() < 0.1:
        parts.insert(int(rng.integers(len(parts) + 1)), _atom(rng, _pick(rng, list("QxyZz"))))
    label = "".join(parts)
    if kind == "mutated":
        chars = list(label)
        for _ in range(int(rng.integers(1, 4))):
            op = _pick(rng, ["insert", "delete", "replace"])
            i = int(rng.integers(len(chars) + 1))
            if op == "insert":
                chars.insert(i, _pick(rng, _LABEL_CHARS))
            elif chars and i < len(chars):
                if op == "delete":
                    del chars[i]
                else:
                    chars[i] = _pick(rng, _LABEL_CHARS)
        label = "".join(chars)
    elif kind == "union":
        sep = _pick(rng, ["⊕", " ⊕ ", "+", "|", " + "])
        label = sep.join(
            [label]
            + ["".join(_atom(rng, f) for f in letters) for _ in range(int(rng.integers(1, 5)))]
        )
    elif kind == "long":
        label = label * int(rng.integers(10, 3000))
    return label


def _form_id(rng) -> object:
    if rng.random() < 0.4:
        return _pick(rng, ["F", "H"]) + str(int(rng.integers(1, 252)))
    return _pick(
        rng,
        [
            f"F{int(rng.integers(0, 300))}",
            f"H{int(rng.integers(0, 250))}",
            "F59",
            "h51",
            " F1 ",
            "F-1",
            "F" + "9" * int(rng.integers(20, 5000)),
            "X1",
            "",
            None,
            59,
            "F59\0",
            "F１",
            "F²",
            "FF1",
            "F1.0",
            "F 1",
            ["F1"],
            "f0x1",
            "H" + "0" * 30 + "1",
            "F1; DROP TABLE forms",
            "%",
            "F%",
            "_",
            b"F1",
            1.5,
            "\u0130" + "1",
        ],
    )


# ------------------------------------------------------------------------------ inputs


@dataclasses.dataclass
class Input:
    """One generated input: what it is, and the call (run in the worker)."""

    desc: str
    call: object  # () -> value
    kind: str = ""  # a class of input, for the summary
    check: object = None  # (value) -> digest (str), raising _Invariant where one breaks
    extra: dict = dataclasses.field(default_factory=dict)


class _Invariant(Exception):
    """A broken invariant of a returned value (counted as a crash)."""


#: the speed benchmark's scene types, then two cases more
_SCENES = [
    *SCENES.values(),
    "p3g1f2s1b1B1c1R2r1a2u1W3T1t1D3Z3",
    "p3g1f1b1B1c2T1t13R2u9Z3a2",
]


def _points(rng, n: int, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, str]:
    w, h = size
    kind = _weighted(
        rng,
        {
            "uniform": 14,
            "scene": 18,
            "translation": 6,
            "identity": 3,
            "homography": 5,
            "three_points": 4,
            "one_point": 2,
            "collinear": 3,
            "duplicates": 3,
            "huge": 3,
            "tiny": 2,
            "near_max": 1,
            "nan_inf": 5,
            "outside": 3,
            "quantized": 3,
            "large_n": 1,
            "zero": 1,
            "subnormal": 1,
            "mixed_scale": 1,
        },
    )
    x1 = rng.uniform(0, (w, h), (n, 2))
    if kind == "uniform":
        return x1, rng.uniform(0, (w, h), (n, 2)), kind
    if kind == "scene":
        from motionforms import synthetic

        lab = _pick(rng, _SCENES)
        try:
            s = synthetic.scene(
                lab,
                np.random.default_rng(int(rng.integers(2**32))),
                n=max(n, 8),
                noise=float(_pick(rng, [0.0, 0.3, 0.5, 2.0])),
                outliers=float(_pick(rng, [0.0, 0.0, 0.2, 0.5])),
                image_size=(max(w, 64), max(h, 64)),
            )
            return s.x1, s.x2, f"scene {lab}"
        except Exception as exc:  # the generator's limits: uniform instead
            return x1, rng.uniform(0, (w, h), (n, 2)), f"uniform (scene {type(exc).__name__})"
    if kind == "translation":
        return x1, x1 + rng.uniform(-30, 30, 2) + rng.normal(0, 0.3, x1.shape), kind
    if kind == "identity":
        return x1, x1.copy(), kind
    if kind == "homography":
        H = np.eye(3) + rng.normal(0, 0.05, (3, 3)) * [[1, 1, 100], [1, 1, 100], [1e-4, 1e-4, 0]]
        p = np.c_[x1, np.ones(n)] @ H.T
        with np.errstate(all="ignore"):
            return x1, p[:, :2] / p[:, 2:], kind
    if kind == "three_points":
        base = rng.uniform(0, (w, h), (3, 2))
        idx = rng.integers(0, 3, n)
        return base[idx], base[idx] + rng.uniform(-5, 5, 2), kind
    if kind == "one_point":
        return np.tile(x1[:1], (n, 1)), np.tile(x1[:1] + 1, (n, 1)), kind
    if kind == "collinear":
        t = rng.uniform(0, 1, n)
        a, b = rng.uniform(0, (w, h), (2, 2))
        line = a + t[:, None] * (b - a)
        return line, line + rng.uniform(-5, 5, 2), kind
    if kind == "duplicates":
        k = max(n // int(rng.integers(2, 10)), 1)
        idx = rng.integers(0, k, n)
        x2 = x1 + rng.uniform(-5, 5, 2)
        return x1[idx], x2[idx], kind
    if kind == "huge":
        s = float(_pick(rng, [1e15, 1e30, 1e100, 1e300]))
        return x1 * s * rng.choice([-1, 1], x1.shape), rng.uniform(0, (w, h), (n, 2)) * s, kind
    if kind == "tiny":
        s = float(_pick(rng, [1e-10, 1e-100, 1e-300]))
        return x1 * s, rng.uniform(0, 1, (n, 2)) * s, kind
    if kind == "near_max":
        return np.full((n, 2), 1.7e308) * rng.uniform(0.5, 1, (n, 2)), x1, kind
    if kind == "nan_inf":
        x2 = x1 + rng.uniform(-5, 5, 2)
        for _ in range(int(rng.integers(1, 4))):
            arr = x1 if rng.random() < 0.5 else x2
            if n:
                arr[int(rng.integers(n)), int(rng.integers(2))] = _pick(
                    rng, [np.nan, np.inf, -np.inf]
                )
        return x1, x2, kind
    if kind == "outside":
        f = float(_pick(rng, [-1, 2, 10, 1000]))
        return x1 * f, x1 * f + 3, kind
    if kind == "quantized":
        return np.round(x1), np.round(rng.uniform(0, (w, h), (n, 2))), kind
    if kind == "large_n":
        m = int(rng.integers(1000, 5000))
        y1 = rng.uniform(0, (w, h), (m, 2))
        return y1, y1 + rng.normal(0, 1, (m, 2)) + 2, kind
    if kind == "zero":
        return np.zeros((n, 2)), np.zeros((n, 2)), kind
    if kind == "subnormal":
        return np.full((n, 2), 5e-324), np.full((n, 2), 5e-324) * 2, kind
    # mixed scale: one view in pixels, the other normalised
    return x1, x1 / max(w, h), kind


def _represent(rng, x1: np.ndarray, x2: np.ndarray):
    """The arrays as the caller passes them: most as float arrays, the rest as lists, ragged
    lists, strings, other dtypes, other shapes."""
    how = _weighted(
        rng,
        {
            "array": 70,
            "list": 5,
            "ragged": 3,
            "strings": 2,
            "bigint": 2,
            "dtype": 8,
            "transposed": 2,
            "three_d": 1,
            "flat": 1,
            "three_cols": 1,
            "mismatch_n": 2,
            "scalar": 1,
            "none": 1,
            "masked": 1,
            "readonly": 1,
            "strided": 1,
            "fortran": 1,
            "tuples": 1,
            "mixed_types": 1,
            "dict": 0.5,
            "generator": 0.5,
            "matrix": 0.5,
            "python_ints": 1,
            "nested_empty": 0.5,
        },
    )
    if how == "array":
        return x1, x2, how
    if how == "list":
        return x1.tolist(), x2.tolist(), how
    if how == "ragged":
        a = x1.tolist()
        if a:
            a[int(rng.integers(len(a)))] = a[0][:1]
        return a, x2.tolist(), how
    if how == "strings":
        return [[str(v) for v in r] for r in x1.tolist()], x2, how
    if how == "bigint":
        a = [[int(v) for v in r] if np.isfinite(r).all() else [0, 0] for r in x1]
        if a:
            a[0][0] = 10 ** int(rng.integers(309, 500))
        return a, x2, how
    if how == "dtype":
        dt = _pick(
            rng,
            [
                "f2",
                "f4",
                "g",
                "i1",
                "i2",
                "i4",
                "i8",
                "u1",
                "u8",
                "?",
                "c8",
                "c16",
                "O",
                "U16",
                "S8",
                "M8[s]",
                "m8[s]",
            ],
        )
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if dt in ("M8[s]", "m8[s]"):
                a = np.nan_to_num(x1).astype(np.int64).astype(dt)
            else:
                a = x1.astype(dt)
        return (
            a,
            x2.astype(dt) if rng.random() < 0.5 and dt not in ("M8[s]", "m8[s]") else x2,
            (f"dtype {dt}"),
        )
    if how == "transposed":
        return x1.T, x2.T, how
    if how == "three_d":
        return x1[:, :, None], x2[:, :, None], how
    if how == "flat":
        return x1.ravel(), x2.ravel(), how
    if how == "three_cols":
        return np.c_[x1, np.ones(len(x1))], np.c_[x2, np.ones(len(x2))], how
    if how == "mismatch_n":
        return x1, x2[: max(len(x2) - int(rng.integers(1, 5)), 0)], how
    if how == "scalar":
        return _hostile_scalar(rng), x2, how
    if how == "none":
        return None, None, how
    if how == "masked":
        m = np.zeros(x1.shape, bool)
        if len(x1):
            m[0, 0] = True
        return np.ma.array(x1, mask=m), x2, how
    if how == "readonly":
        x1.setflags(write=False)
        return x1, x2, how
    if how == "strided":
        big = np.repeat(x1, 2, axis=0)
        return big[::2], x2, how
    if how == "fortran":
        return np.asfortranarray(x1), np.asfortranarray(x2), how
    if how == "tuples":
        return tuple(map(tuple, x1.tolist())), tuple(map(tuple, x2.tolist())), how
    if how == "mixed_types":
        a = x1.tolist()
        if a:
            a[0][1] = _pick(rng, ["1", None, [1], "nan", b"1"])
        return a, x2, how
    if how == "dict":
        return {"x": x1}, x2, how
    if how == "generator":
        return (tuple(r) for r in x1.tolist()), x2, how
    if how == "matrix":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return np.asmatrix(x1), np.asmatrix(x2), how
    if how == "python_ints":
        return np.round(np.nan_to_num(x1)).astype(int).tolist(), x2, how
    return [[]] * len(x1), x2, how


def _image_size_arg(rng, size):
    if rng.random() > 0.12:
        if rng.random() < 0.08:
            return [size, (size[1], size[0])]
        return size
    return _pick(
        rng,
        [
            (0, 0),
            (-640, 480),
            (640,),
            (640, 480, 3),
            "640x480",
            None,
            640,
            (np.nan, 480),
            (np.inf, 480),
            (1e300, 1e300),
            (10**400, 480),
            (1, 1),
            (1e-300, 1e-300),
            (640.5, 480.5),
            [[640, 480], [480, 640]],
            [[640, 480]],
            ((640, 480), (0, 0)),
            np.array([640, 480]),
            (np.float32(640), np.int8(100)),
            (True, True),
            ("640", "480"),
            {"w": 640},
            (2**64, 2**64),
            (3, 3),
            (16, 4000),
            (4000, 16),
            np.array([[640, 480], [640, 480]]),
            (640j, 480),
            [(640, 480), (480, 640), (1, 1)],
        ],
    )


def _kwargs(rng, size) -> dict:
    """analyze's keyword arguments: most defaults or valid, some hostile."""
    w, h = size if isinstance(size, tuple) and len(size) == 2 else (640, 480)
    kw: dict = {}
    wild = rng.random() < 0.4  # the rest: valid values only

    def hostile(p=0.08):
        return wild and rng.random() < min(2 * p, 1.0)

    if rng.random() < 0.25:
        kw["focal"] = (
            _hostile_scalar(rng)
            if hostile(0.3)
            else _pick(
                rng,
                [
                    float(rng.uniform(0.5, 2) * max(w, h)),
                    np.float32(700),
                    1e-300,
                    1e9,
                    700,
                    np.int64(800),
                ],
            )
        )
    if rng.random() < 0.15:
        kw["principal_point"] = (
            _pick(
                rng,
                [
                    (1e9, 1e9),
                    (np.nan, 0),
                    [1],
                    "c",
                    (w / 2, h / 2, 1),
                    (10**400, 0),
                    -1,
                    None,
                    ((w / 2, h / 2), (w, h)),
                ],
            )
            if hostile(0.4)
            else _pick(
                rng, [(w / 2, h / 2), np.array([w / 2, h / 2]), ((w - 1) / 2 + 3, (h - 1) / 2 - 2)]
            )
        )
    if rng.random() < 0.2:
        kw["seed"] = (
            _pick(
                rng,
                [
                    -1,
                    2**64,
                    2**63 - 1,
                    1.5,
                    "0",
                    None,
                    True,
                    np.int64(3),
                    np.uint64(2**64 - 1),
                    10**400,
                    np.int8(-1),
                ],
            )
            if hostile(0.4)
            else int(rng.integers(0, 2**31))
        )
    if rng.random() < 0.15:
        kw["criterion"] = _pick(rng, [None, "gric", "g-aic"])
    if hostile(0.05):
        kw["criterion"] = _pick(
            rng,
            [None, "gric", "g-aic", "GRIC", ["gric"], "aic", 3, "", "gric ", b"gric", ("gric",)],
        )
    if rng.random() < 0.12:
        kw["scorer"] = _pick(rng, ["msac", "lmeds"])
    if hostile(0.04):
        kw["scorer"] = _pick(rng, ["ransac", None, 1, ["msac"], "MSAC"])
    if rng.random() < 0.12:
        kw["threshold_px"] = (
            _hostile_scalar(rng) if hostile(0.5) else float(_loguniform(rng, 0.1, 50))
        )
    if rng.random() < 0.12:
        kw["min_noise_px"] = (
            _hostile_scalar(rng)
            if hostile(0.5)
            else float(_pick(rng, [0.0, 0.25, 0.75, 3.0, 20.0]))
        )
    kw["cases"] = bool(rng.random() < 0.1)
    if hostile(0.03):
        kw["cases"] = _pick(rng, ["yes", None, 2, np.bool_(True), [True]])
    if rng.random() < 0.15:
        kw["distortion"] = (
            bool(rng.random() < 0.5)
            if not hostile(0.2)
            else _pick(rng, ["no", None, 0, np.bool_(False)])
        )
    if hostile(0.03):
        kw["options"] = _options(rng)
    return kw


def _options(rng):
    from motionforms.options import AnalyzeOptions

    if rng.random() < 0.2:
        return _pick(rng, [{}, "fast", 1, AnalyzeOptions()])
    o = AnalyzeOptions()
    stage = _pick(rng, [f.name for f in dataclasses.fields(o)])
    part = getattr(o, stage)
    name = _pick(rng, [f.name for f in dataclasses.fields(part)])
    value = _pick(
        rng, [-1, 0, float("nan"), float("inf"), "x", None, True, 1.5, (1,), (), -0.5, (1, 2, 3)]
    )
    try:
        return dataclasses.replace(o, **{stage: dataclasses.replace(part, **{name: value})})
    except Exception:  # a dataclass that checks on construction
        return o


def _check_analysis(a) -> str:
    from motionforms.analysis import Analysis, Status

    if not isinstance(a, Analysis):
        raise _Invariant(f"analyze returned {type(a).__name__}, not an Analysis")
    d = a.to_dict()
    try:
        text = json.dumps(d, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise _Invariant(f"to_dict() is not strict JSON: {exc}") from None
    if not isinstance(a.status, Status):
        raise _Invariant(f"status {a.status!r} is not a Status")
    if a.status == Status.OK:
        if a.selected is None:
            raise _Invariant("status ok without a selected form")
        if not np.isfinite(np.asarray(a.selected.M, float)).all():
            raise _Invariant(f"status ok with a non-finite matrix ({a.selected.form})")
        sel = d["selected"]
        if any(v is None for v in np.ravel(sel.get("matrix", [])).tolist()):
            raise _Invariant("status ok with a None entry in the JSON matrix")
    return text


def gen_api(rng, d: Path) -> Input:
    from motionforms import analyze

    size = (int(_loguniform(rng, 16, 4000)), int(_loguniform(rng, 16, 4000)))
    if rng.random() < 0.3:
        size = _pick(rng, [(640, 480), (800, 600), (64, 64), (33, 700), (4000, 3000), (1920, 1080)])
    n = int(
        _pick(rng, [0, 1, 3, 4, 5, 7, 8, 12, 20, 50])
        if rng.random() < 0.25
        else rng.integers(8, 301)
    )
    x1, x2, pts = _points(rng, n, size)
    a1, a2, rep = _represent(rng, x1, x2)
    image_size = _image_size_arg(rng, size)
    kw = _kwargs(rng, size)
    desc = (
        f"analyze(<{pts}, {rep}, N={len(x1)}>, image_size={_short(image_size, 60)}, "
        + ", ".join(f"{k}={_short(v, 60)}" for k, v in kw.items())
        + ")"
    )
    return Input(
        desc,
        lambda: analyze(a1, a2, image_size=image_size, **kw),
        kind=f"{pts.split(' ')[0]}/{rep.split(' ')[0]}",
        check=_check_analysis,
    )


_SIDE_BANDS = [16, 32, 64, 128, 256, 512, 1024, 2048, 4001]
_N_BANDS = [8, 16, 50, 200, 800, 2001]


def _band(v: float, edges: list[int]) -> str:
    for lo, hi in zip(edges, edges[1:]):
        if lo <= v < hi:
            return f"{lo}-{hi - 1}"
    return f">={edges[-1]}"


def gen_random_matches(rng, d: Path) -> Input:
    from motionforms import analyze

    w = int(round(_loguniform(rng, 16, 4000)))
    h = int(round(min(max(w * _loguniform(rng, 1 / 4, 4), 16), 4000)))
    n = int(round(_loguniform(rng, 8, 2000)))
    x1 = rng.uniform(0, (w, h), (n, 2))
    portrait = rng.random() < 0.1
    size2 = (h, w) if portrait else (w, h)
    x2 = rng.uniform(0, size2, (n, 2))
    if rng.random() < 0.15:
        x1, x2 = np.floor(x1), np.floor(x2)
    seed = int(rng.integers(0, 1000))
    cases = bool(rng.random() < 0.2)
    image_size = [(w, h), size2] if portrait else (w, h)
    desc = f"analyze(uniform random N={n}, image_size={image_size}, seed={seed}, cases={cases})"
    extra = {
        "side": min(w, h),
        "side_band": _band(min(w, h), _SIDE_BANDS),
        "n_band": _band(n, _N_BANDS),
        "size": [w, h],
        "n": n,
    }
    return Input(
        desc,
        lambda: analyze(x1, x2, image_size=image_size, seed=seed, cases=cases),
        kind=extra["side_band"],
        check=_check_analysis,
        extra=extra,
    )


def _check_matches(v) -> str:
    x1, x2 = v
    for a in (x1, x2):
        if not isinstance(a, np.ndarray) or a.ndim != 2 or a.shape[1] != 2 or a.dtype != float:
            raise _Invariant(
                f"read_matches returned {type(a).__name__} "
                f"{getattr(a, 'shape', None)} {getattr(a, 'dtype', None)}"
            )
    if x1.shape != x2.shape:
        raise _Invariant(f"read_matches returned shapes {x1.shape} and {x2.shape}")
    with np.errstate(all="ignore"):  # inf - inf: not the reader's warning
        return f"{x1.shape} {float(np.nansum(x1)) + float(np.nansum(x2))!r}"


def _check_image(v) -> str:
    if not isinstance(v, np.ndarray) or v.ndim != 2 or v.dtype != np.uint8 or 0 in v.shape:
        raise _Invariant(
            f"read_image returned {type(v).__name__} {getattr(v, 'shape', None)} "
            f"{getattr(v, 'dtype', None)}"
        )
    return f"{v.shape} {int(v.sum())}"


def gen_readers(rng, d: Path) -> Input:
    from motionforms import analyze_images
    from motionforms.io import read_image, read_matches

    what = _weighted(rng, {"read_matches": 55, "read_image": 30, "analyze_images": 15})
    if what == "read_matches":
        p, kind = _matches_file(rng, d, valid_share=0.15)
        if rng.random() < 0.03:
            p = _pick(rng, [p.encode(), Path(p), str(d) + "/\0m.csv", 3])
        return Input(
            f"read_matches(<{kind}>)",
            lambda: read_matches(p),
            kind=f"matches/{kind}",
            check=_check_matches,
        )
    p1, p2, kind = _image_pair(rng, d)
    if what == "read_image":
        p = p2 if rng.random() < 0.8 else p1
        if rng.random() < 0.03:
            p = _pick(rng, [p.encode(), Path(p), str(d) + "/\0a.png"])
        return Input(
            f"read_image(<{kind}>)", lambda: read_image(p), kind=f"image/{kind}", check=_check_image
        )
    features = _pick(rng, ["sift", "orb", "orb", "sift", "sift", "orb", "surf"])
    cases = bool(rng.random() < 0.2)
    return Input(
        f"analyze_images(<{kind}>, features={features!r}, cases={cases})",
        lambda: analyze_images(p1, p2, features=features, cases=cases),
        kind=f"images/{kind}",
        check=_check_analysis,
    )


def _check_video(v) -> str:
    d = v.to_dict()
    try:
        json.dumps(d, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise _Invariant(f"VideoAnalysis.to_dict() is not strict JSON: {exc}") from None
    d.pop("timing", None)
    return json.dumps(d, sort_keys=True, default=str)


def gen_video(rng, d: Path) -> Input:
    from motionforms.video import analyze_video

    p, kind = _video_file(rng, d)
    kw: dict = {"progress": False}
    wild = rng.random() < 0.3
    kw["max_frames"] = (
        _pick(rng, [2, 3, 4, 6, 8])
        if not wild or rng.random() > 0.3
        else _pick(rng, [0, 1, -1, None, 1.5, "3", 10**20, np.int64(4)])
    )
    if rng.random() < 0.15:
        kw["step"] = _pick(rng, [1, 2, 3])
    if rng.random() < 0.3:
        kw["pairs"] = _pick(rng, ["consecutive", "first-last", "both", "both"])
    if rng.random() < 0.1:
        kw["focal"] = _pick(rng, [500.0, 100, np.float32(300)])
    if rng.random() < 0.1:
        kw["features"] = _pick(rng, ["sift", "orb"])
    if wild and rng.random() < 0.3:
        kw["step"] = _pick(rng, [0, -1, 1.5, "1", None, 10**20])
    if wild and rng.random() < 0.3:
        kw["pairs"] = _pick(rng, ["all", None, "BOTH"])
    if wild and rng.random() < 0.3:
        kw["focal"] = _pick(
            rng,
            [
                500.0,
                100,
                0,
                -1,
                float("nan"),
                float("inf"),
                "x",
                1e-300,
                10**400,
                np.float32(300),
                [300],
            ],
        )
    if wild and rng.random() < 0.3:
        kw["principal_point"] = _pick(
            rng, [(40, 30), (np.nan, np.nan), [1], "c", (1e9, 1e9), (10**400, 0)]
        )
    if wild and rng.random() < 0.2:
        kw["features"] = _pick(rng, ["surf", None, "ORB"])
    kw["cases"] = bool(rng.random() < 0.3)
    if wild and rng.random() < 0.2:
        kw["seed"] = _pick(rng, [-1, 1.5, "0", 2**64, 7])
    desc = (
        f"analyze_video(<{kind}>, "
        + ", ".join(f"{k}={_short(v, 40)}" for k, v in kw.items() if k != "progress")
        + ")"
    )
    return Input(desc, lambda: analyze_video(p, **kw), kind=kind.split(" ")[0], check=_check_video)


def gen_catalog(rng, d: Path) -> Input:
    from motionforms import catalog
    from motionforms.cases.labels import parse_set

    what = _weighted(rng, {"parse_set": 40, "case": 40, "form": 20})
    if what == "form":
        fid = _form_id(rng)

        def call():
            f = catalog.form(fid)
            return json.dumps(f.to_dict(), sort_keys=True, default=str)

        return Input(f"catalog.form({_short(fid, 80)})", call, kind="form", check=str)
    label = _label(rng)
    if what == "parse_set":

        def call():
            cs = parse_set(label)
            first = []
            for i, c in enumerate(cs):
                if i >= 5:
                    break
                first.append(c.label)
            return f"{len(cs)} {cs.label[:200]} {first}"

        return Input(f"parse_set({_short(label, 120)})", call, kind="parse_set", check=str)
    paper = bool(rng.random() < 0.3)
    full = bool(rng.random() < 0.3)

    def call():
        info = catalog.case(label, paper=paper)
        return json.dumps(
            info.to_dict() if full else [info.label, info.forms, info.status],
            sort_keys=True,
            default=str,
        )

    return Input(f"catalog.case({_short(label, 120)}, paper={paper})", call, kind="case", check=str)


# --------------------------------------------------------------------------------- CLI


def _num_arg(rng, valid: list[str]) -> str:
    if rng.random() < 0.93:
        return _pick(rng, valid)
    return _pick(
        rng,
        [
            "nan",
            "inf",
            "-inf",
            "-1",
            "0",
            "1e400",
            "1e-400",
            "10" * 50,
            "0x10",
            "abc",
            "",
            " ",
            "-5e3",
            "١٢٣",
            "1_000",
            "1.5",
            "2" * 4400,
            "-0",
        ],
    )


_JUNK_TOKENS = [
    "catalog",
    "stats",
    "forms",
    "form",
    "case",
    "analyze",
    "video",
    "--json",
    "--kind",
    "H",
    "F",
    "Q",
    "--paper",
    "--matches",
    "--image-size",
    "640",
    "480",
    "--focal",
    "--seed",
    "-1",
    "--criterion",
    "gric",
    "--features",
    "orb",
    "--max-frames",
    "--step",
    "--pairs",
    "--no-cases",
    "--min-noise",
    "-h",
    "--",
    "-",
    "--image-size-2",
    "--principal-point",
    "--example",
    "F59",
    "g1f1",
    "x",
    "--unknown",
    "-x",
    "=",
    "--json=1",
    "--seed=3",
    "\u00e9",
    "💥",
    "''",
]


def gen_cli(rng, d: Path) -> Input:
    what = _weighted(
        rng,
        {
            "stats": 4,
            "forms": 4,
            "form": 8,
            "case": 14,
            "build": 2,
            "matches": 30,
            "images": 12,
            "example": 1,
            "video": 12,
            "junk": 10,
            "help": 2,
        },
    )
    argv: list[str]
    if what == "stats":
        argv = ["catalog", "stats"]
    elif what == "forms":
        argv = ["catalog", "forms"] + (
            ["--kind", _pick(rng, ["H", "F", "h", "Q", ""])] if rng.random() < 0.7 else []
        )
    elif what == "form":
        fid = _form_id(rng)
        argv = ["catalog", "form", fid if isinstance(fid, str) else str(fid)]
    elif what == "case":
        labels = [_label(rng) for _ in range(int(rng.integers(1, 4)))]
        argv = ["catalog", "case", *[x if isinstance(x, str) else repr(x) for x in labels]]
        if rng.random() < 0.3:
            argv.append("--paper")
    elif what == "build":
        argv = [
            "catalog",
            "build",
            *_pick(
                rng, [[], ["--output", "c.sqlite", "--in-package"], ["--check", "--in-package"]]
            ),
        ]
    elif what in ("matches", "images", "example"):
        argv = ["analyze"]
        if what == "matches":
            size = _pick(rng, [(640, 480), (800, 600), (2000, 1500), (64, 64), (33, 700)])
            p, kind = _matches_file(rng, d, valid_share=0.6, size=size)
            argv += ["--matches", os.path.relpath(p, d) if rng.random() < 0.5 else p]
            if rng.random() < 0.9:
                argv += [
                    "--image-size",
                    _num_arg(rng, [str(size[0])]),
                    _num_arg(rng, [str(size[1])]),
                ]
            if rng.random() < 0.08:
                argv += [
                    "--image-size-2",
                    _num_arg(rng, ["480", "600"]),
                    _num_arg(rng, ["640", "800"]),
                ]
        elif what == "images":
            p1, p2, kind = _image_pair(rng, d, pair_weight=90)
            argv += [p1, p2]
            if rng.random() < 0.05:
                argv.append(p1)
            if rng.random() < 0.4:
                argv += [
                    "--features",
                    _pick(rng, ["sift", "orb", "orb", "sift", "sift", "orb", "surf"]),
                ]
            if rng.random() < 0.05:
                argv += ["--report", "report"]
        else:
            kind = "example"
            argv += ["--example"]
        if rng.random() < 0.15:
            argv += ["--focal", _num_arg(rng, ["700", "1000", "300.5"])]
        if rng.random() < 0.1:
            argv += [
                "--principal-point",
                _num_arg(rng, ["320", "400"]),
                _num_arg(rng, ["240", "300"]),
            ]
        if rng.random() < 0.15:
            argv += ["--seed", _num_arg(rng, ["0", "1", "42"])]
        if rng.random() < 0.1:
            argv += ["--criterion", _pick(rng, ["gric", "g-aic", "aic"])]
        if rng.random() < 0.1:
            argv += ["--min-noise", _num_arg(rng, ["0.25", "0.75", "2"])]
    elif what == "video":
        p, kind = _video_file(rng, d)
        argv = ["video", p]
        if rng.random() < 0.9:
            argv += ["--max-frames", _num_arg(rng, ["2", "3", "4", "6"])]
        if rng.random() < 0.2:
            argv += ["--step", _num_arg(rng, ["1", "2"])]
        if rng.random() < 0.2:
            argv += ["--pairs", _pick(rng, ["consecutive", "first-last", "both", "all"])]
        if rng.random() < 0.5:
            argv.append("--no-cases")
        if rng.random() < 0.1:
            argv += ["--focal", _num_arg(rng, ["300", "500"])]
        if rng.random() < 0.1:
            argv += ["--features", _pick(rng, ["sift", "orb"])]
        if rng.random() < 0.03:
            argv += ["--report", "report"]
    elif what == "junk":
        argv = [_pick(rng, _JUNK_TOKENS) for _ in range(int(rng.integers(0, 8)))]
    else:
        argv = _pick(
            rng,
            [
                ["--help"],
                ["--version"],
                ["analyze", "-h"],
                ["catalog", "--help"],
                ["video", "--help"],
            ],
        )
    if what not in ("help", "junk", "build") and rng.random() < 0.6:
        at = len(argv) if rng.random() < 0.85 or len(argv) <= 2 else int(rng.integers(2, len(argv)))
        argv.insert(at, "--json")
    if what != "build" and "build" in argv:  # never a real build (a minute; it writes)
        argv = [("bild" if a == "build" else a) for a in argv]
    argv = [a.replace("\0", "0") for a in argv]
    kind = {"matches": "analyze-matches", "images": "analyze-images", "video": "video"}.get(
        what, what
    )
    return Input("motionforms " + " ".join(_short(a, 60) for a in argv), lambda: argv, kind=kind)


GENERATORS = {
    "api": gen_api,
    "random_matches": gen_random_matches,
    "readers": gen_readers,
    "catalog": gen_catalog,
    "video": gen_video,
    "cli": gen_cli,
}

_USAGE_START = re.compile(r"^usage: ")
_ERROR_LINE = re.compile(r"^motionforms( [\w-]+)*: error: ")
_NOTES = ("motionforms: compiling the numerical kernels", "report: ")


def check_cli(argv: list[str], rc: int, out: str, err: str) -> tuple[str, list[str], str]:
    """(outcome, problems, digest) of one run of the command line."""
    problems = []
    if "Traceback (most recent call last)" in err:
        problems.append("traceback")
    if rc not in (0, 1, 2):
        problems.append(f"exit code {rc}")
    lines = err.splitlines()
    i = 0
    if lines and _USAGE_START.match(lines[0]):
        i = 1
        while i < len(lines) and lines[i].startswith(" "):
            i += 1
    rest = [x for x in lines[i:] if not x.startswith(_NOTES)]
    error_line = ""
    if rc in (1, 2):
        if len(rest) != 1:
            problems.append(f"{len(rest)} error lines")
        elif not _ERROR_LINE.match(rest[0]):
            problems.append("error line not 'motionforms: error: ...'")
        error_line = rest[-1] if rest else ""
    elif rc == 0 and lines and i:
        problems.append("usage printed on success")
    helping = any(a in ("-h", "--help", "--version") for a in argv)
    as_json = "--json" in argv and "--" not in argv and not helping
    payload = out
    if as_json and (rc == 0 or (rc in (1, 2) and not problems)):
        try:
            doc = json.loads(out)
        except ValueError:
            problems.append("--json output is not JSON")
            doc = None
        if rc in (1, 2) and doc is not None:
            e = doc.get("error") if isinstance(doc, dict) else None
            if not isinstance(e, dict) or set(e) != {"type", "message"}:
                problems.append("--json error is not {'error': {'type', 'message'}}")
            elif e["message"] not in error_line:
                problems.append("--json error message differs from the stderr line")
        if isinstance(doc, dict):
            doc.pop("timing", None)
            payload = json.dumps(doc, sort_keys=True)
    # the video's speed (frames/s, "timing" in JSON) is the one part of an output that is
    # the machine's, not the input's
    payload = re.sub(r"[0-9.]+ frames/s", "<speed> frames/s", payload)
    digest = f"exit {rc}\n{payload}\n{error_line}"
    if problems:
        return "crash", problems, digest
    return ("result" if rc == 0 else "expected_error"), [], digest


def _limit_as(limit: int):
    def f():
        if limit:
            soft, hard = resource.getrlimit(resource.RLIMIT_AS)
            resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
        os.setsid()

    return f


def run_cli(argv, cwd: Path, timeout: float, mem_limit: int, address_space: int) -> dict:
    """Run the command line in a subprocess, polling its memory; its exit, output, peak."""
    out_p, err_p = cwd / ".stdout", cwd / ".stderr"
    # Linux refuses to exec an argument of MAX_ARG_STRLEN (32 pages) or more (E2BIG): no
    # command line can receive one, so such an argument is cut to what one can
    argv = [a if len(os.fsencode(a)) < MAX_ARG else os.fsdecode(os.fsencode(a)[: MAX_ARG - 8])
            for a in argv]  # fmt: skip
    with open(out_p, "wb") as fo, open(err_p, "wb") as fe:
        p = subprocess.Popen(
            [sys.executable, "-m", "motionforms.cli", *argv],
            cwd=cwd,
            stdout=fo,
            stderr=fe,
            stdin=subprocess.DEVNULL,
            preexec_fn=_limit_as(address_space),
        )
    t0 = time.monotonic()
    killed = None
    seen = 0
    while True:
        pid, status, ru = os.wait4(p.pid, os.WNOHANG)
        if pid:
            break
        rss = _vmrss_kb(p.pid)
        seen = max(seen, rss)
        if killed is None:
            if rss * 1024 > mem_limit:
                killed = "memory"
            elif time.monotonic() - t0 > timeout:
                killed = "hang"
            if killed:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(p.pid, signal.SIGKILL)
        time.sleep(0.02)
    p.returncode = os.waitstatus_to_exitcode(status)
    out = out_p.read_bytes().decode("utf-8", "replace")
    err = err_p.read_bytes().decode("utf-8", "replace")
    return {
        "rc": p.returncode,
        "stdout": out,
        "stderr": err,
        "killed": killed,
        "peak_kb": max(ru.ru_maxrss, seen),
        "seconds": time.monotonic() - t0,
    }


# ------------------------------------------------------------------------------ worker


def _expected(exc: BaseException) -> bool:
    from motionforms.errors import MotionformsError

    return isinstance(exc, MotionformsError)


def run_one(
    target: str,
    idx: int,
    seed: int,
    tmp_root: Path,
    limits: dict,
    reraise: bool = False,
    notify=None,
) -> dict:
    """Generate input ``idx`` of ``target`` and run it here; its record. ``notify(info)`` is
    called with the input's description once it is generated, before it runs."""
    d = Path(tmp_root) / f"{target}-{idx}"
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    rec: dict = {"target": target, "idx": idx}
    try:
        rng = np.random.default_rng([seed, TARGET_ID[target], idx])
        try:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                inp = GENERATORS[target](rng, d)
        except Exception as exc:
            if reraise:
                raise
            rec.update(
                outcome="harness",
                desc="(generation failed)",
                error={
                    "type": type(exc).__name__,
                    "message": str(exc)[:500],
                    "location": _location(exc.__traceback__)[1],
                },
            )
            return rec
        rec.update(desc=inp.desc, kind=inp.kind, extra=inp.extra)
        if notify is not None:
            notify({"desc": inp.desc, "kind": inp.kind, "extra": inp.extra})
        if target == "cli":
            argv = inp.call()
            rec["argv"] = argv
            r = run_cli(
                argv, d, limits["timeout"]["cli"], limits["memory"], limits["address_space"]
            )
            rec["seconds"] = r["seconds"]
            rec["peak_kb"] = r["peak_kb"]
            rec["rc"] = r["rc"]
            if reraise:
                print(
                    "argv:",
                    argv,
                    "\nexit:",
                    r["rc"],
                    "\n--- stdout\n" + r["stdout"][-4000:] + "\n--- stderr\n" + r["stderr"][-4000:],
                )
            if r["killed"]:
                rec["outcome"] = r["killed"]
                rec["error"] = {
                    "type": "Timeout" if r["killed"] == "hang" else "MemoryLimit",
                    "message": f"killed after {r['seconds']:.1f} s at "
                    f"{r['peak_kb'] / 1024:.0f} MiB",
                    "location": "?",
                }
                return rec
            outcome, problems, digest = check_cli(argv, r["rc"], r["stdout"], r["stderr"])
            rec["outcome"] = outcome
            rec["digest"] = digest.replace(str(d), "<dir>")
            if problems:
                tb_lines = [x for x in r["stderr"].splitlines() if x.startswith('  File "')]
                last = r["stderr"].strip().splitlines()[-1:] or [""]
                where = tb_lines[-1].strip() if tb_lines else last[0][:120]
                where = re.sub(r'File ".*?/(motionforms/[^"]+)"', r"\1", where)
                etype = last[0].split(":")[0][:60] if "traceback" in problems else problems[0]
                rec["error"] = {
                    "type": f"CLI {etype}",
                    "message": "; ".join(problems) + ": " + r["stderr"][-600:],
                    "location": where,
                }
            elif outcome == "expected_error":
                rec["error"] = {
                    "type": f"exit {r['rc']}",
                    "message": r["stderr"].splitlines()[-1][:300] if r["stderr"].strip() else "",
                }
            return rec
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                value = inp.call()
                digest = inp.check(value) if inp.check else ""
                rec["outcome"] = "result"
                rec["digest"] = str(digest).replace(str(d), "<dir>")
                if target == "random_matches" and value.status == "ok" and value.selected:
                    rec["outcome"] = "false_ok"
                    rec["extra"]["form"] = value.selected.form
                if target in ("api", "random_matches") or rec["desc"].startswith("analyze_images"):
                    rec["status"] = str(value.status)
            except _Invariant as exc:
                if reraise:
                    raise
                rec["outcome"] = "crash"
                rec["error"] = {
                    "type": "InvariantError",
                    "message": str(exc)[:500],
                    "location": "check of the returned value",
                }
            except Exception as exc:
                if reraise:
                    raise
                where, last = _location(exc.__traceback__)
                msg = str(exc).replace(str(d), "<dir>")
                rec["error"] = {
                    "type": type(exc).__name__,
                    "message": msg[:500],
                    "location": where,
                    "last_frame": last,
                }
                if _expected(exc) and msg.strip():
                    rec["outcome"] = "expected_error"
                    rec["digest"] = f"{type(exc).__name__}: {msg}"
                elif isinstance(exc, MemoryError):
                    rec["outcome"] = "memory"
                else:
                    rec["outcome"] = "crash"
        rec["seconds"] = time.perf_counter() - t0
        ws = []
        for w in caught:
            fn = str(w.filename).replace("\\", "/")
            i = fn.rfind("/motionforms/")
            fn = fn[i + 1 :] if i >= 0 else "/".join(fn.split("/")[-2:])
            ws.append(f"{w.category.__name__} {fn}:{w.lineno}: {str(w.message)[:100]}")
        if ws:
            rec["warnings"] = sorted(set(ws))
        return rec
    finally:
        shutil.rmtree(d, ignore_errors=True)


def _warm_up() -> None:
    import motionforms
    from motionforms import analyze, catalog, synthetic
    from motionforms.io import read_image, read_matches  # noqa: F401
    from motionforms.video import analyze_video  # noqa: F401

    s = synthetic.scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(0), n=60)
    analyze(s.x1, s.x2, image_size=s.image_size)
    catalog.case("g1f1s1c1t1R1u24Z3a2").to_dict()
    assert motionforms.__version__


def worker_main(conn, seed: int, tmp_root: str, limits: dict, log_path: str) -> None:
    fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    backstop = limits["address_space"]
    note = None
    if backstop:
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        resource.setrlimit(resource.RLIMIT_AS, (backstop, hard))
    t0 = time.perf_counter()
    try:
        _warm_up()
    except MemoryError:  # the backstop is too tight for numba or OpenCV: drop it
        resource.setrlimit(resource.RLIMIT_AS, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
        note = "RLIMIT_AS dropped: the warm-up failed under it"
        backstop = 0
        _warm_up()
    hwm_ok = _reset_hwm()
    conn.send(
        (
            "ready",
            os.getpid(),
            {
                "startup_s": time.perf_counter() - t0,
                "baseline_kb": _vmrss_kb(os.getpid()),
                "address_space": backstop,
                "note": note,
                "clear_refs": hwm_ok,
            },
        )
    )
    while True:
        msg = conn.recv()
        if msg[0] == "stop":
            return
        _, target, idx = msg
        hwm_ok = _reset_hwm()
        base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        rec = run_one(
            target, idx, seed, Path(tmp_root), limits, notify=lambda i: conn.send(("calling", i))
        )
        if target != "cli":
            rec["peak_kb"] = (
                _vmrss_kb(os.getpid(), "VmHWM")
                if hwm_ok
                else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
            )
            rec["peak_source"] = "VmHWM" if hwm_ok else f"ru_maxrss (before: {base} kB)"
        rec["pid"] = os.getpid()
        conn.send(("done", rec))


class Slot:
    """A worker process and the input it runs."""

    def __init__(self, n: int, ctx, args):
        self.n, self.ctx, self.args = n, ctx, args
        self.proc = self.conn = None
        self.pid = None
        self.ready = False
        self.task = None
        self.calling = None
        self.t0 = 0.0
        self.seen_kb = 0
        self.info: dict = {}
        self.starts = 0

    def start(self):
        parent, child = self.ctx.Pipe()
        seed, tmp_root, limits, logs = self.args
        log = str(Path(logs) / f"worker-{self.n}.log")
        self.proc = self.ctx.Process(
            target=worker_main, args=(child, seed, tmp_root, limits, log), daemon=True
        )
        self.proc.start()
        child.close()
        self.conn, self.pid, self.ready, self.task = parent, self.proc.pid, False, None
        self.starts += 1
        self.started_at = time.monotonic()

    def kill(self):
        if self.proc is not None:
            with contextlib.suppress(Exception):
                os.kill(self.proc.pid, signal.SIGKILL)
            self.proc.join(5)
            with contextlib.suppress(Exception):
                self.conn.close()
        self.proc = self.conn = None
        self.ready, self.task = False, None

    def stop(self):
        if self.proc is not None and self.ready and self.task is None:
            with contextlib.suppress(Exception):
                self.conn.send(("stop",))
            self.proc.join(10)
        self.kill()


# ------------------------------------------------------------------------------ parent


def plan(inputs: int, targets: list[str], counts: dict) -> dict[str, int]:
    shares = {t: SHARES[t] for t in targets}
    total = sum(shares.values())
    out = {t: int(round(inputs * s / total)) for t, s in shares.items()}
    out.update({t: int(n) for t, n in counts.items() if t in targets})
    return out


def interleave(n_per: dict[str, int]) -> list[tuple[str, int]]:
    tasks = [(i / max(n, 1), TARGET_ID[t], t, i) for t, n in n_per.items() for i in range(n)]
    tasks.sort()
    return [(t, i) for _, _, t, i in tasks]


def run_all(args) -> dict:
    out = Path(args.out)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    (out / "crashes").mkdir(parents=True, exist_ok=True)
    for old in (out / "crashes").iterdir():
        if old.is_file():
            old.unlink()
    n_per = plan(args.inputs, args.targets, dict(args.count))
    tasks = collections.deque(interleave(n_per))
    timeouts = dict(TIMEOUTS)
    if args.timeout is not None:
        timeouts = {t: float(args.timeout) for t in timeouts}
    for t, v in args.target_timeout:
        timeouts[t] = float(v)
    limits = {"timeout": timeouts, "memory": args.memory_limit, "address_space": args.address_space}
    tmp_root = Path(tempfile.mkdtemp(prefix="motionforms-fuzz-"))
    ctx = mp.get_context("spawn")
    slots = [
        Slot(k, ctx, (args.seed, str(tmp_root), limits, str(out / "logs")))
        for k in range(args.workers)
    ]
    records: list[dict] = []
    notes: list[str] = []
    repeats: collections.deque = collections.deque()  # (target, idx, avoid pid, first record)
    repeat_results: list[dict] = []
    worker_info: list[dict] = []
    t_start = time.monotonic()
    last_print = t_start
    total = len(tasks)
    done_main = 0

    def finish(slot: Slot, rec: dict):
        nonlocal done_main
        target, idx, first = slot.task
        rec.setdefault("pid", slot.pid)
        rec["wall_s"] = round(time.monotonic() - slot.t0, 3)
        rec["peak_kb"] = max(rec.get("peak_kb") or 0, slot.seen_kb)
        if (
            rec.get("outcome") in ("result", "expected_error", "false_ok")
            and rec["peak_kb"] * 1024 > args.memory_limit
        ):
            rec["outcome"] = "memory"
            rec.setdefault("error", {"type": "PeakOverLimit", "message": "", "location": ""})
        if first is None:
            records.append(rec)
            done_main += 1
            if (
                idx % _repeat_every(target) == 0
                and args.repeat
                and rec.get("outcome") in ("result", "expected_error", "false_ok")
            ):
                repeats.append((target, idx, rec["pid"], rec))
        else:
            same = rec.get("outcome") == first.get("outcome") and rec.get("digest") == first.get(
                "digest"
            )
            entry = {
                "target": target,
                "idx": idx,
                "pids": [first.get("pid"), rec.get("pid")],
                "same": same,
                "desc": first.get("desc"),
            }
            if not same:
                a, b = str(first.get("digest")), str(rec.get("digest"))
                k = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
                entry.update(
                    outcomes=[first.get("outcome"), rec.get("outcome")],
                    at=k,
                    first=a[max(k - 80, 0) : k + 80],
                    second=b[max(k - 80, 0) : k + 80],
                )
            repeat_results.append(entry)
        slot.task = None

    def take(slot: Slot):
        for j, (t, i, avoid, first) in enumerate(repeats):
            if avoid != slot.pid:
                del repeats[j]
                return (t, i, first)
        if tasks:
            t, i = tasks.popleft()
            return (t, i, None)
        return None

    try:
        for s in slots:
            s.start()
        while tasks or repeats or any(s.task for s in slots):
            for s in slots:
                if s.proc is None or (not s.proc.is_alive() and s.task is None):
                    s.kill()
                    s.start()
                if s.ready and s.task is None:
                    task = take(s)
                    if (
                        task is None
                        and repeats
                        and not tasks
                        and not any(o.task for o in slots if o is not s)
                    ):
                        s.stop()  # only this process is left: repeat in a fresh one
                        s.start()
                        continue
                    if task:
                        s.task, s.t0, s.seen_kb, s.calling = task, time.monotonic(), 0, None
                        s.conn.send(("run", task[0], task[1]))
            conns = [s.conn for s in slots if s.conn is not None]
            for c in mp_wait(conns, timeout=0.05):
                s = next(x for x in slots if x.conn is c)
                try:
                    msg = c.recv()
                except (EOFError, OSError):
                    code = s.proc.exitcode if s.proc else None
                    if s.proc is not None:
                        s.proc.join(2)
                        code = s.proc.exitcode
                    if s.task is not None:
                        rec = {
                            "target": s.task[0],
                            "idx": s.task[1],
                            "outcome": "crash",
                            "error": {
                                "type": f"WorkerDied(exit {code})",
                                "message": "the worker process died (a signal, an abort)",
                                "location": "?",
                            },
                        }
                        if code is not None and code < 0 and -code == signal.SIGKILL:
                            rec["outcome"] = "memory"  # the kernel's OOM killer
                        if s.calling is None:  # it died generating the input: ours
                            rec["outcome"] = "harness"
                            rec["error"]["type"] += " generating the input"
                        rec.update(s.calling or {"desc": "(while generating)"})
                        finish(s, rec)
                    elif not s.ready and limits["address_space"]:
                        # numba or OpenCV cannot start under the backstop: run without it
                        notes.append(
                            f"a worker died starting under RLIMIT_AS (exit {code}): "
                            "the backstop is dropped"
                        )
                        limits["address_space"] = 0
                    elif not s.ready:
                        raise RuntimeError(
                            f"worker {s.n} died while starting (exit {code}); see {out / 'logs'}"
                        ) from None
                    s.kill()
                    continue
                if msg[0] == "ready":
                    s.ready = True
                    s.info = msg[2]
                    if msg[2].get("note") and msg[2]["note"] not in notes:
                        notes.append(msg[2]["note"])
                    worker_info.append({"worker": s.n, "pid": msg[1], **msg[2]})
                elif msg[0] == "calling":
                    s.calling = msg[1]
                elif msg[0] == "done":
                    finish(s, msg[1])
            now = time.monotonic()
            for s in slots:
                if s.task is None or s.proc is None:
                    continue
                rss = _vmrss_kb(s.pid)
                s.seen_kb = max(s.seen_kb, rss)
                target = s.task[0]
                limit = timeouts[target] + (15.0 if target == "cli" else 0.0)
                why = None
                if rss * 1024 > args.memory_limit:
                    why = "memory"
                elif now - s.t0 > limit:
                    why = "hang"
                if why:
                    rec = {
                        "target": target,
                        "idx": s.task[1],
                        "outcome": why,
                        "peak_kb": s.seen_kb,
                        "wall_s": round(now - s.t0, 3),
                        "error": {
                            "type": "Timeout" if why == "hang" else "MemoryLimit",
                            "message": f"killed after {now - s.t0:.1f} s at {rss / 1024:.0f} MiB",
                            "location": "?",
                        },
                    }
                    rec.update(s.calling or {"desc": "(while generating)"})
                    task = s.task
                    s.kill()
                    s.task = task
                    finish(s, rec)
                    s.start()
            if now - last_print > args.progress_every:
                last_print = now
                c = collections.Counter(r["outcome"] for r in records)
                print(
                    f"[{now - t_start:7.0f} s] {done_main}/{total} inputs, "
                    + ", ".join(f"{k} {v}" for k, v in sorted(c.items()))
                    + f"; repeats {len(repeat_results)}",
                    flush=True,
                )
    finally:
        for s in slots:
            s.stop()
        shutil.rmtree(tmp_root, ignore_errors=True)
    wall = time.monotonic() - t_start
    return {
        "records": records,
        "repeats": repeat_results,
        "workers": worker_info,
        "wall_s": wall,
        "plan": n_per,
        "timeouts": timeouts,
        "tmp_root": str(tmp_root),
        "tmp_removed": not tmp_root.exists(),
        "notes": notes,
    }


def _describe(rec: dict, seed: int, tmp_root) -> None:
    """The description of an input whose worker was killed (regenerated here, not run)."""
    d = Path(tempfile.mkdtemp(prefix="describe-"))
    try:
        rng = np.random.default_rng([seed, TARGET_ID[rec["target"]], rec["idx"]])
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            inp = GENERATORS[rec["target"]](rng, d)
        rec["desc"], rec["kind"], rec["extra"] = inp.desc, inp.kind, inp.extra
    except Exception as exc:  # pragma: no cover
        rec["desc"] = f"(description failed: {type(exc).__name__})"
    finally:
        shutil.rmtree(d, ignore_errors=True)


# ----------------------------------------------------------------------------- summary


def _machine() -> dict:
    mem = None
    with contextlib.suppress(OSError, ValueError, IndexError):
        for line in open("/proc/meminfo"):
            if line.startswith("MemTotal:"):
                mem = round(int(line.split()[1]) / 1024**2, 1)
    import platform

    return {
        "cores": os.cpu_count(),
        "ram_gib": mem,
        "python": platform.python_version(),
        "platform": platform.platform(),
    }


def _repro_file(path: Path, rec: dict, seed: int) -> None:
    err = rec.get("error") or {}
    text = (
        f'"""{rec["outcome"]}: {err.get("type")} at {err.get("location")}\n\n'
        f"{rec['target']} input {rec['idx']} of seed {seed}: {rec.get('desc', '')}\n"
        f"{str(err.get('message', ''))[:300]}\n"
        '"""\n\nimport sys\n\n'
        f"sys.path.insert(0, {str(BENCH)!r})\nimport fuzz  # noqa: E402\n\n"
        f"fuzz.repro({rec['target']!r}, {rec['idx']}, seed={seed})\n"
    )
    path.write_text(text)
    path.with_suffix(".json").write_text(json.dumps(rec, indent=1, default=str))


def summarise(res: dict, args, argv: list[str]) -> dict:
    records = res["records"]
    out = Path(args.out)
    outcomes = ("result", "expected_error", "crash", "hang", "memory", "false_ok", "harness")
    per = {}
    for t, n in res["plan"].items():
        rs = [r for r in records if r["target"] == t]
        c = collections.Counter(r["outcome"] for r in rs)
        secs = [r.get("seconds") or r.get("wall_s") or 0 for r in rs]
        per[t] = {
            "planned": n,
            "inputs": len(rs),
            **{o: c.get(o, 0) for o in outcomes},
            "seconds_total": round(sum(secs), 1),
            "seconds_max": round(max(secs), 2) if secs else None,
        }
    groups: dict = {}
    for r in records:
        if r["outcome"] not in ("crash", "hang", "memory", "harness"):
            continue
        e = r.get("error") or {}
        key = (r["outcome"], r["target"], e.get("type"), e.get("location"))
        g = groups.setdefault(
            key,
            {
                "outcome": r["outcome"],
                "target": r["target"],
                "type": e.get("type"),
                "location": e.get("location"),
                "count": 0,
                "example": r,
            },
        )
        g["count"] += 1
    failures = []
    for k, g in enumerate(sorted(groups.values(), key=lambda g: -g["count"])):
        r = g["example"]
        name = re.sub(r"[^A-Za-z0-9_]+", "_", f"{k:02d}_{g['outcome']}_{g['target']}_{g['type']}")
        name = name[:80]
        _repro_file(out / "crashes" / f"{name}.py", r, args.seed)
        failures.append(
            {k2: g[k2] for k2 in ("outcome", "target", "type", "location", "count")}
            | {
                "example": f"{r['target']}:{r['idx']}",
                "desc": r.get("desc"),
                "message": (r.get("error") or {}).get("message", "")[:300],
                "repro": f"crashes/{name}.py",
            }
        )
    peaks = sorted((r for r in records if r.get("peak_kb")), key=lambda r: -r["peak_kb"])
    top = [
        {
            "input": f"{r['target']}:{r['idx']}",
            "peak_mib": round(r["peak_kb"] / 1024, 1),
            "outcome": r["outcome"],
            "desc": r.get("desc", "")[:200],
        }
        for r in peaks[:5]
    ]
    rm = [r for r in records if r["target"] == "random_matches"]
    trials = [r for r in rm if r["outcome"] in ("result", "false_ok")]
    fo = [r for r in trials if r["outcome"] == "false_ok"]
    bands: dict = {}
    for key in ("side_band", "n_band"):
        b: dict = {}
        for r in trials:
            band = (r.get("extra") or {}).get(key, "?")
            e = b.setdefault(band, {"trials": 0, "false_ok": 0})
            e["trials"] += 1
            e["false_ok"] += r["outcome"] == "false_ok"
        bands[key] = dict(
            sorted(b.items(), key=lambda kv: int(kv[0].split("-")[0]) if kv[0][0].isdigit() else 0)
        )
    reps = res["repeats"]
    mism = [r for r in reps if not r["same"]]
    warns = collections.Counter()
    warn_ex = {}
    for r in records:
        for w in r.get("warnings", []):
            warns[w] += 1
            warn_ex.setdefault(w, f"{r['target']}:{r['idx']}")
    cli = [r for r in records if r["target"] == "cli"]
    baseline = max((w.get("baseline_kb") or 0) for w in res["workers"]) if res["workers"] else 0
    summary = {
        "command": " ".join([sys.executable, *argv]),
        "seed": args.seed,
        "inputs": len(records),
        "wall_s": round(res["wall_s"], 1),
        "machine": _machine(),
        "code": code_version(),
        "limits": {
            "memory_limit_mib": args.memory_limit // (1 << 20),
            "address_space_mib": args.address_space // (1 << 20),
            "address_space_in_force": bool(res["workers"])
            and all(w.get("address_space") for w in res["workers"]),
            "timeouts_s": res["timeouts"],
            "workers": args.workers,
        },
        "workers": res["workers"],
        "targets": per,
        "totals": {o: sum(p[o] for p in per.values()) for o in outcomes},
        "failures": failures,
        "memory": {
            "peak_mib": top[0]["peak_mib"] if top else None,
            "top5": top,
            "worker_baseline_mib": round(baseline / 1024, 1),
            "over_limit": sum(r["outcome"] == "memory" for r in records),
        },
        "false_ok": {
            "trials": len(trials),
            "false_ok": len(fo),
            "share": round(len(fo) / len(trials), 4) if trials else None,
            "by_shorter_side": bands["side_band"],
            "by_matches": bands["n_band"],
            "cases": [
                {
                    "input": f"random_matches:{r['idx']}",
                    "form": r["extra"].get("form"),
                    "size": r["extra"].get("size"),
                    "n": r["extra"].get("n"),
                }
                for r in fo
            ],
        },
        "determinism": {
            "repeats": len(reps),
            "mismatches": len(mism),
            "by_target": dict(collections.Counter(r["target"] for r in reps)),
            "mismatched": mism[:20],
        },
        "api_status": dict(
            collections.Counter(
                r.get("status", r["outcome"]) for r in records if r["target"] == "api"
            )
        ),
        "cli_exit_codes": dict(collections.Counter(str(r.get("rc")) for r in cli)),
        "warnings": [
            {"warning": w, "count": n, "example": warn_ex[w]} for w, n in warns.most_common(30)
        ],
        "kinds": {
            t: dict(
                collections.Counter(
                    r.get("kind", "?") for r in records if r["target"] == t
                ).most_common(40)
            )
            for t in res["plan"]
        },
        "slowest": [
            {
                "input": f"{r['target']}:{r['idx']}",
                "seconds": round(r.get("seconds") or r.get("wall_s") or 0, 2),
                "desc": r.get("desc", "")[:160],
            }
            for r in sorted(records, key=lambda r: -(r.get("seconds") or r.get("wall_s") or 0))[:5]
        ],
        "temp_dir_removed": res["tmp_removed"],
        "notes": res["notes"],
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    (out / "records.jsonl").write_text("".join(json.dumps(r, default=str) + "\n" for r in records))
    md = _markdown(summary)
    (out / "summary.md").write_text(md)
    return summary


def _markdown(s: dict) -> str:
    L = [
        f"# Fuzz run: {s['inputs']} inputs, seed {s['seed']}",
        "",
        f"`{s['command']}`",
        "",
        f"Wall time {s['wall_s']} s on {s['machine']['cores']} cores, "
        f"{s['machine']['ram_gib']} GiB; {s['limits']['workers']} workers; memory limit "
        f"{s['limits']['memory_limit_mib']} MiB per input, RLIMIT_AS "
        f"{s['limits']['address_space_mib'] or 'none'} MiB "
        f"({'in force' if s['limits']['address_space_in_force'] else 'not in force'} in the "
        f"workers); code {s['code'].get('commit')}"
        f"{' (modified)' if s['code'].get('sources_modified') else ''}.",
        "",
        "| target | inputs | result | expected error | crash | hang | memory | false ok | "
        "harness | s total | s max |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t, p in s["targets"].items():
        L.append(
            f"| {t} | {p['inputs']} | {p['result']} | {p['expected_error']} | {p['crash']} | "
            f"{p['hang']} | {p['memory']} | {p['false_ok']} | {p['harness']} | "
            f"{p['seconds_total']} | {p['seconds_max']} |"
        )
    t = s["totals"]
    L.append(
        f"| **all** | {s['inputs']} | {t['result']} | {t['expected_error']} | {t['crash']} | "
        f"{t['hang']} | {t['memory']} | {t['false_ok']} | {t['harness']} | | |"
    )
    fo, m, d = s["false_ok"], s["memory"], s["determinism"]
    L += [
        "",
        f"False 'ok' (random matches 'ok' with a form): {fo['false_ok']} of {fo['trials']}"
        f" ({100 * (fo['share'] or 0):.2f} %)."
        if fo["trials"]
        else "",
        "",
        "| shorter side px | trials | false ok |",
        "|---|---|---|",
    ]
    L += [f"| {b} | {v['trials']} | {v['false_ok']} |" for b, v in fo["by_shorter_side"].items()]
    L += ["", "| matches | trials | false ok |", "|---|---|---|"]
    L += [f"| {b} | {v['trials']} | {v['false_ok']} |" for b, v in fo["by_matches"].items()]
    if fo["cases"]:
        L += [
            "",
            "False 'ok' inputs: "
            + ", ".join(
                f"{c['input']} ({c['form']}, {c['size'][0]}x{c['size'][1]}, N={c['n']})"
                for c in fo["cases"][:20]
            ),
        ]
    L += [
        "",
        f"Peak memory: {m['peak_mib']} MiB (worker baseline {m['worker_baseline_mib']} MiB);"
        f" inputs over the limit: {m['over_limit']}. Top 5:",
        "",
    ]
    L += [f"- {x['input']}: {x['peak_mib']} MiB ({x['outcome']}) {x['desc']}" for x in m["top5"]]
    L += [
        "",
        f"Determinism: {d['repeats']} inputs run again in another process "
        f"({', '.join(f'{k} {v}' for k, v in d['by_target'].items())}); "
        f"mismatches: {d['mismatches']}.",
    ]
    for x in d["mismatched"]:
        L.append(
            f"- {x['target']}:{x['idx']} {x.get('outcomes')} at {x.get('at')}: "
            f"`{x.get('first', '')[:120]}` vs `{x.get('second', '')[:120]}` ({x['desc']})"
        )
    L += ["", f"## Failures ({len(s['failures'])} groups)", ""]
    if not s["failures"]:
        L.append("None.")
    for f in s["failures"]:
        L.append(
            f"- **{f['outcome']}** {f['target']} `{f['type']}` at `{f['location']}` x"
            f"{f['count']}: {f['example']} `{(f['desc'] or '')[:200]}`: "
            f"{f['message'][:200]!r} (repro: `{f['repro']}`)"
        )
    if s["warnings"]:
        L += ["", "## Warnings (not counted as failures)", ""]
        L += [f"- {w['count']} x `{w['warning']}` (e.g. {w['example']})" for w in s["warnings"]]
    L += [
        "",
        f"CLI exit codes: {s['cli_exit_codes']}; api statuses: {s['api_status']}.",
        "",
        "Slowest inputs: " + "; ".join(f"{x['input']} {x['seconds']} s" for x in s["slowest"]),
        "",
        f"Temporary directory removed: {s['temp_dir_removed']}.",
        "",
    ]
    L += [f"Note: {n}" for n in s["notes"]]
    return "\n".join(L)


def repro(target: str, idx: int, seed: int = 0) -> None:
    """Regenerate input ``idx`` of ``target`` and run it in this process (its traceback shown)."""
    tmp = Path(tempfile.mkdtemp(prefix="motionforms-repro-"))
    try:
        limits = {"timeout": TIMEOUTS, "memory": 2 * GIB, "address_space": 0}
        rec = {"target": target, "idx": idx}
        _describe(rec, seed, tmp)
        print(f"{target} input {idx} of seed {seed}: {rec['desc']}", flush=True)
        rec = run_one(target, idx, seed, tmp, limits, reraise=True)
        print(json.dumps({k: v for k, v in rec.items() if k != "digest"}, indent=1, default=str))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _pair(text: str) -> tuple[str, int]:
    k, _, v = text.partition("=")
    if k not in TARGETS or not v:
        raise argparse.ArgumentTypeError(f"expected TARGET=NUMBER, got {text!r}")
    return k, float(v) if "." in v else int(v)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--inputs", type=int, default=10_000, help="inputs in all (default 10000)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=max(1, min(os.cpu_count() or 1, 2)))
    ap.add_argument("--out", default="fuzz-out", help="output directory")
    ap.add_argument("--targets", nargs="+", choices=TARGETS, default=list(TARGETS))
    ap.add_argument(
        "--count",
        type=_pair,
        action="append",
        default=[],
        metavar="TARGET=N",
        help="inputs of one target, instead of its share of --inputs",
    )
    ap.add_argument(
        "--timeout",
        type=float,
        default=None,
        help="per-input timeout in seconds for every target (default: 60 s for "
        "api, random_matches, video and cli, 20 s for readers and catalog)",
    )
    ap.add_argument("--target-timeout", type=_pair, action="append", default=[], metavar="TARGET=S")
    ap.add_argument(
        "--memory-limit", type=_parse_size, default=2 * GIB, help="peak RSS per input (default 2G)"
    )
    ap.add_argument(
        "--address-space",
        type=_parse_size,
        default=8 * GIB,
        help="RLIMIT_AS of the workers and the CLI's processes (default 8G; 0: none)",
    )
    ap.add_argument(
        "--no-repeat", dest="repeat", action="store_false", help="skip the determinism repeats"
    )
    ap.add_argument("--progress-every", type=float, default=30.0, metavar="S")
    ap.add_argument(
        "--repro",
        metavar="TARGET:INDEX",
        help="run one input in this process and show its traceback",
    )
    args = ap.parse_args(argv)
    if args.repro:
        t, _, i = args.repro.partition(":")
        repro(t, int(i), args.seed)
        return 0
    res = run_all(args)
    s = summarise(res, args, [sys.argv[0], *argv])
    print(_markdown(s))
    print(f"written: {Path(args.out) / 'summary.json'}, {Path(args.out) / 'summary.md'}")
    bad = s["totals"]["crash"] + s["totals"]["hang"] + s["totals"]["memory"]
    bad += s["totals"]["harness"] + s["determinism"]["mismatches"]
    share = s["false_ok"]["share"] or 0.0
    return 1 if bad or share > 0.01 else 0


if __name__ == "__main__":
    sys.exit(main())
