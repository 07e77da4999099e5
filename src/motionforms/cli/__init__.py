"""The ``motionforms`` command: a thin layer over the Python API.

Exit codes and error output: ``errors._EXIT_CODES`` (the epilog of ``--help``). The commands
are in :mod:`.commands`, their text output in :mod:`.text`.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
from collections.abc import Sequence

from .. import __version__
from ..errors import CatalogMissingError, MotionformsError
from .commands import (
    _cmd_analyze,
    _cmd_build,
    _cmd_case,
    _cmd_form,
    _cmd_forms,
    _cmd_lens,
    _cmd_stats,
    _cmd_video,
)
from .errors import _EXIT_CODES, CLIError, UsageError, _Parser
from .quiet import captured_stderr
from .text import _print_json

__all__ = ["main"]


def _count(text: str) -> int:
    """A positive integer argument (argparse's ``type``)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {n}")
    return n


def _limit_flags(s: argparse.ArgumentParser, matches: bool = True) -> None:
    from ..options import LimitOptions

    if matches:
        s.add_argument("--max-matches", type=_count, metavar="N", default=LimitOptions.max_matches,
                       help="refuse more matches (default %(default)s; 1.6 kB each)")  # fmt: skip
    s.add_argument("--max-pixels", type=_count, metavar="N", default=LimitOptions.max_pixels,
                   help="refuse larger images or frames, read from the header (default "
                   "%(default)s)")  # fmt: skip


def _parser() -> argparse.ArgumentParser:
    from ..options import PlausibilityOptions

    p = _Parser(
        prog="motionforms",
        description=__doc__.split("\n\n")[0],
        epilog=_EXIT_CODES,
    )
    p.add_argument("--version", action="version", version=f"motionforms {__version__}")
    p.add_argument(
        "-v", "--verbose", action="store_true",
        help="also show the messages of the libraries underneath (OpenCV, libpng, libjpeg, "
        "FFmpeg) and Python's warnings, captured while the command runs",
    )  # fmt: skip
    sub = p.add_subparsers(dest="command", required=True)
    cat = sub.add_parser("catalog", help="the case catalog: forms and cases")
    csub = cat.add_subparsers(dest="catalog_command", required=True)

    s = csub.add_parser("stats", help="counts of cases and forms")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_stats)

    s = csub.add_parser("forms", help="list the forms")
    s.add_argument("--kind", choices=["H", "F"])
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_forms)

    s = csub.add_parser("form", help="one form with its cases")
    s.add_argument("id", help="form id such as F59 or H51")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_form)

    s = csub.add_parser("case", help="derive and classify cases by label")
    s.add_argument("labels", nargs="+", metavar="LABEL")
    s.add_argument(
        "--paper", action="store_true", help="read labels as the papers' tables meant them"
    )
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_case)

    s = sub.add_parser("analyze", help="select the particular case of two views' matches")
    s.add_argument("images", nargs="*", metavar="IMAGE", help="two images (features matched)")
    s.add_argument("--features", choices=["sift", "orb"], default="sift")
    s.add_argument("--report", metavar="DIR", help="write an HTML report (images only)")
    s.add_argument("--example", action="store_true",
                   help="analyse the bundled example pair (a rectified stereo pair)")  # fmt: skip
    s.add_argument("--matches", metavar="FILE", help="CSV (x1,y1,x2,y2 header) or .npy (N, 4)")
    s.add_argument("--image-size", nargs=2, type=float, metavar=("W", "H"))
    s.add_argument("--image-size-2", nargs=2, type=float, metavar=("W", "H"),
                   help="the second image's size, where it differs (a portrait frame)")  # fmt: skip
    s.add_argument("--focal", type=float, help="focal length in pixels, if known")
    s.add_argument("--principal-point", nargs=2, type=float, metavar=("CX", "CY"))
    s.add_argument(
        "--centre-std", type=float, metavar="SHARE", default=PlausibilityOptions.centre_std,
        help="where a case assumes the principal point at the image centre (none given), its "
        "standard deviation about it, a share of the image size (default %(default)s; 0: "
        "taken as exact): each value's error with it is shown beside the noise's",
    )  # fmt: skip
    s.add_argument(
        "--lens", type=float, metavar="LAMBDA",
        help="a known lens: the division model's lambda per px^2 about the image centre (as the "
        "JSON's distortion.lambda_per_px2; about k1 / f^2 of a calibration), instead of the "
        "lens tests; a negative one as --lens=-9e-7",
    )  # fmt: skip
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--criterion", choices=["gric", "g-aic"], default=None)
    s.add_argument(
        "--min-noise", type=float, metavar="PX",
        help="floor of the estimated noise level (default 0.75 px for images, 0.25 for matches)",
    )  # fmt: skip
    _limit_flags(s)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_analyze)

    s = sub.add_parser(
        "lens", help="one lens (division model) for several image pairs of one camera"
    )
    s.add_argument(
        "images",
        nargs="+",
        metavar="IMAGE",
        help="pairs of images, A1 B1 A2 B2 ...: each pair's features matched",
    )
    s.add_argument("--features", choices=["sift", "orb"], default="sift")
    s.add_argument("--seed", type=int, default=0)
    _limit_flags(s, matches=False)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_lens)

    s = sub.add_parser("video", help="the case of every frame pair, and the motion phases")
    s.add_argument("file", metavar="FILE")
    s.add_argument("--pairs", choices=["consecutive", "first-last", "both"], default="consecutive")
    s.add_argument("--step", type=int, default=1, help="keep every K-th frame")
    s.add_argument("--max-frames", type=int, default=None, metavar="N")
    s.add_argument("--focal", type=float)
    s.add_argument("--principal-point", nargs=2, type=float, metavar=("CX", "CY"))
    s.add_argument("--features", choices=["sift", "orb"], default="sift")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--no-cases", action="store_true", help="skip the backtracking to cases")
    s.add_argument("--lens", type=float, metavar="LAMBDA",
                   help="the camera's known lens: lambda per px^2 of the division model about the "
                   "principal point (--lens=-5e-7); every track is undistorted first")  # fmt: skip
    s.add_argument("--report", metavar="DIR", help="write an HTML report")
    _limit_flags(s, matches=False)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_video)

    s = csub.add_parser(
        "build", help="derive the whole catalog into --output PATH (or --check the shipped one)"
    )
    s.add_argument("--check", action="store_true", help="re-derive and compare, write nothing")
    s.add_argument(
        "--output", metavar="PATH",
        help="the catalog file to write (required unless --in-package; with --check: the file "
        "to verify, default the one shipped in the package)",
    )  # fmt: skip
    s.add_argument(
        "--in-package", action="store_true",
        help="overwrite the catalog shipped in the installed package",
    )  # fmt: skip
    s.add_argument("--workers", type=_count, default=None, help="processes (default: all cores)")
    s.add_argument("--no-symbolic", action="store_true", help="skip the symbolic confirmation")
    s.set_defaults(func=_cmd_build)
    return p


def _note_compilation(args) -> None:
    if args.func in (_cmd_analyze, _cmd_video, _cmd_lens):
        from ..estimation.kernels import compiled

        if not compiled():
            print("motionforms: compiling the numerical kernels (first run only, about 30 s)",
                  file=sys.stderr)  # fmt: skip


def _report_error(exc: BaseException, as_json: bool, type_name: str | None = None) -> None:
    """One line on stderr; with ``--json`` also the error as a JSON object on stdout."""
    message = " ".join(str(exc).split())  # one line, whatever the exception's text
    line = f"{getattr(exc, 'prog', 'motionforms')}: error: {message}"
    print(line, file=sys.stderr)
    if as_json:
        name = type_name or getattr(exc, "type_name", None) or type(exc).__name__
        _print_json({"error": {"type": name, "message": message}})


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        sys.stderr.write(getattr(exc, "usage", ""))  # as argparse does
        _report_error(exc, "--json" in argv)
        return 2
    as_json = bool(getattr(args, "json", False))
    with captured_stderr(show=args.verbose):
        try:
            _note_compilation(args)
            return args.func(args)
        except (CLIError, MotionformsError) as exc:
            _report_error(exc, as_json)
            return 2
        except CatalogMissingError as exc:
            _report_error(exc, as_json)
            return 1
        except BrokenPipeError:  # pragma: no cover - e.g. piping into head
            return 0
        except OSError as exc:  # a report directory that cannot be written, a full disk
            where = f" ({exc.filename})" if exc.filename else ""
            _report_error(CLIError(f"{exc.strerror or exc}{where}"), as_json,
                          type(exc).__name__)  # fmt: skip
            return 2
        except KeyboardInterrupt:  # pragma: no cover
            return 130
        except Exception as exc:  # noqa: BLE001 - a bug: one line, not a traceback
            if os.environ.get("MOTIONFORMS_DEBUG"):
                traceback.print_exc(file=sys.stderr)
            where = traceback.extract_tb(exc.__traceback__)[-1]
            at = f"{os.path.basename(where.filename)}:{where.lineno}"
            msg = (f"internal error: {type(exc).__name__}: {exc} (at {at}; a bug: please "
                   "report it with the command line; MOTIONFORMS_DEBUG=1 shows the "
                   "traceback)")  # fmt: skip
            _report_error(RuntimeError(msg), as_json, "InternalError")
            return 3
