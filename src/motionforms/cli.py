"""The ``motionforms`` command: a thin layer over the Python API.

Exit codes and error output: ``_EXIT_CODES`` (the epilog of ``--help``).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from . import __version__
from .errors import MotionformsError

__all__ = ["main"]


class CLIError(Exception):
    """An error reported as one line on stderr; ``type_name`` is the error's type in the JSON
    report (the library's exception a command turned into a CLIError, by default CLIError)."""

    def __init__(self, message: str, type_name: str | None = None):
        super().__init__(message)
        self.type_name = type_name or type(self).__name__


class UsageError(CLIError):
    """Arguments that the command line parser rejects."""


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors raised (for main to report them, in JSON too) not exited."""

    def error(self, message: str):
        exc = UsageError(message)
        exc.prog, exc.usage = self.prog, self.format_usage()
        raise exc


_EXIT_CODES = (
    "exit codes: 0 success; 1 `catalog build --check` found differences, or the catalog file "
    "is missing; 2 bad input or arguments. Errors are one line on stderr (a usage error after "
    "the usage); with --json, also "
    '{"error": {"type": ..., "message": ...}} on stdout.'
)


def _print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def _table(rows: list[list[str]], header: list[str]) -> str:
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    line = lambda r: "  ".join(str(x).ljust(w) for x, w in zip(r, widths)).rstrip()  # noqa: E731
    return "\n".join([line(header), line(["-" * w for w in widths])] + [line(r) for r in rows])


#: The physical parameters in the order and the units printed.
_PHYSICAL = [
    ("rotation_angle_deg", "rotation angle", "°"),
    ("rotation_axis", "rotation axis", ""),
    ("translation_direction", "translation direction", ""),
    ("focal_px", "focal", " px"),
    ("focal_1_px", "focal, first view", " px"),
    ("focal_2_px", "focal, second view", " px"),
    ("focal_ratio", "focal ratio (second / first)", ""),
    ("principal_point_px", "principal point", " px"),
    ("principal_point_1_px", "principal point, first view", " px"),
    ("principal_point_2_px", "principal point, second view", " px"),
]


def _value_text(v, std, unit: str) -> str:
    def one(x, s):
        if s is None or x is None:
            return "not determined by the data"
        return f"{x:.6g} ± {s:.2g}{unit}"

    if isinstance(v, list):
        vals = ", ".join("not determined" if x is None else f"{x:.4g}" for x in v)
        stds = None if std is None or any(s is None for s in std) else max(std)
        return f"({vals})" + ("" if stds is None else f" ± {stds:.2g}") + unit
    return one(v, std)


def _parameters_text(p: dict) -> str:
    """The backtracked case and its physical parameters, one per line."""
    if not p:
        return ""
    if p.get("case") is None:
        return f"case: none recovered ({p.get('reason', '')})"
    lines = [f"case: {p['case']}: {p.get('case_description', '')}"]
    shown = set()
    for key, name, unit in _PHYSICAL:
        if isinstance(p.get(key), dict):
            lines.append(f"  {name}: {_value_text(p[key]['value'], p[key]['std'], unit)}")
            shown.add(key)
    for key, v in p.items():  # any other physical parameter (e.g. skew)
        if key not in shown and isinstance(v, dict) and "value" in v and key != "raw":
            lines.append(f"  {key}: {_value_text(v['value'], v['std'], '')}")
    assumed = p.get("assumed", {})
    if "focal_px" in assumed:
        lines.append(f"  assumed, not given: focal {assumed['focal_px']:.6g} px")
    if "principal_point_px" in assumed:
        cx, cy = assumed["principal_point_px"]
        lines.append(f"  assumed, not given: principal point ({cx:.6g}, {cy:.6g}) px")
    return "\n".join(lines)


def _matrix_text(entries: Sequence[str]) -> str:
    rows = [entries[i * 3 : i * 3 + 3] for i in range(3)]
    w = max(len(e) for e in entries)
    return "\n".join("  [ " + "  ".join(e.rjust(w) for e in r) + " ]" for r in rows)


# ------------------------------------------------------------------------------- catalog


def _cmd_stats(args) -> int:
    from . import catalog

    s = catalog.stats()
    if args.json:
        _print_json(s)
        return 0
    c = s["cases"]
    h = c["homographic"]
    print(f"cases: {c['intrinsic']} intrinsic x {c['extrinsic']} extrinsic = {c['total']}")
    print(
        f"homographic: {h['orthographic']} orthographic + {h['para-perspective']} "
        f"para-perspective + {h['perspective']} perspective = {h['total']}"
    )
    print(
        f"fundamental: {c['fundamental']} (Appendix C, s1); derived with s2, s3: "
        f"{c['fundamental_derived']}"
    )
    print(
        f"forms: {s['forms']['H']} H, {s['forms']['F']} F "
        f"({s['forms_printed']['H']} H, {s['forms_printed']['F']} F under Tables 1-2 as printed)"
    )
    inc = s["incompatible"]
    print(
        f"incompatible: {inc['H']} H, {inc['F']} F ({inc['F_appendix_c']} of Appendix C's); "
        f"reducible: {s['reducible']['H']} H, {s['reducible']['F']} F"
    )
    return 0


def _cmd_forms(args) -> int:
    from . import catalog

    fs = catalog.forms(args.kind)
    if args.json:
        _print_json([f.to_dict() for f in fs])
        return 0
    rows = [
        [f.id, f.paper_id or "-", " ".join(f.pattern), f.parameters, f.dof,
         "yes" if f.det_zero else "no", f.case_count, f.paper_case_count]
        for f in fs
    ]  # fmt: skip
    print(_table(rows, ["id", "paper", "pattern", "p", "dof", "det=0", "cases", "paper cases"]))
    return 0


def _cmd_form(args) -> int:
    from . import catalog

    try:
        f = catalog.form(args.id)
    except catalog.UnknownFormError as exc:
        raise CLIError(str(exc), type(exc).__name__) from None
    if args.json:
        d = f.to_dict()
        d["description"] = f.description
        d["common"] = f.common
        d["cases"] = f.descriptions()
        d["paper_cases"] = f.descriptions(paper=True)
        d["basis"] = f.basis.tolist()
        _print_json(d)
        return 0
    det = "identically 0" if f.det_zero else "not identically 0"
    paper = f.paper_id if f.paper_id else "-"
    print(f"{f.id} ({f.kind}, paper #{paper}): {f.parameters} parameters, {f.dof} dof, det {det}")
    print(_matrix_text(list(f.pattern)))
    print(f"description: {f.description}")
    for paper, n in ((False, f.case_count), (True, f.paper_case_count)):
        print(f"cases ({n}, {'the papers reading' if paper else 'Tables 1-2 as printed'}):")
        for t in f.descriptions(paper) or [{"cases": "-", "description": ""}]:
            print(f"  {t['cases']}" + (f"\n      {t['description']}" if t["description"] else ""))
    return 0


def _cmd_case(args) -> int:
    from . import catalog

    out = []
    for label in args.labels:
        try:
            info = catalog.case(label, paper=args.paper)
        except (catalog.LabelError, catalog.CaseNotInCatalogError) as exc:
            raise CLIError(str(exc), type(exc).__name__) from None
        out.append(info)
    if args.json:
        _print_json([i.to_dict() for i in out])
        return 0
    for info in out:
        print(f"{info.label}  [{info.reading} reading]")
        print(f"  {info.description}")
        if info.kind is None or not info.forms:
            print(f"  {info.status}: {info.note or ''}")
            continue
        extra = " (reducible: one form per component)" if len(info.forms) > 1 else ""
        print(f"  {info.kind}, form {', '.join(info.forms)}{extra}")
        print(_matrix_text(info.matrix))
    return 0


def _cmd_build(args) -> int:
    from .catalog import build as b
    from .catalog import store
    from .progress import progress_bar

    shipped = store.shipped_path()
    if args.check:
        if args.in_package:
            raise CLIError("--check writes nothing: leave out --in-package")
        bar = progress_bar("confirming")
        data, problems = b.check(args.output, workers=args.workers, progress=bar)
        status = "differs" if problems else "matches"
        print(f"re-derived {len(data.cases)} cases, {len(data.forms)} forms in "
              f"{data.seconds:.1f} s: the catalog {args.output or shipped} {status}")  # fmt: skip
        for p in problems:
            print("  " + p)
        return 1 if problems else 0
    if args.output and args.in_package:
        raise CLIError("give either --output PATH or --in-package, not both")
    if not args.output and not args.in_package:
        raise CLIError(
            "give the catalog file to write with --output PATH (or --in-package to overwrite "
            f"the catalog shipped in the package, {shipped}; --check verifies without writing)"
        )
    out = shipped if args.in_package else args.output
    if args.in_package:
        print(f"motionforms: WARNING: overwriting the catalog shipped in the package: {shipped} "
              "(every use of this installation reads it)", file=sys.stderr)  # fmt: skip
    bar = progress_bar("confirming")
    data = b.build(out, workers=args.workers, symbolic=not args.no_symbolic, progress=bar)
    print(f"derived {len(data.cases)} cases, {len(data.forms)} forms in {data.seconds:.1f} s: "
          f"wrote {out}")  # fmt: skip
    return 0


# ------------------------------------------------------------------------------- analyze


def _cmd_analyze(args) -> int:
    from .analysis import DEFAULT_MIN_NOISE_PX, FEATURE_MIN_NOISE_PX, analyze, analyze_images
    from .io import read_matches

    if args.example:
        from importlib import resources

        ex = resources.files("motionforms.examples")
        args.images = [str(ex / "aloeL.jpg"), str(ex / "aloeR.jpg")]
    if args.images and args.matches:
        raise CLIError("give either two images or --matches FILE, not both")
    kw = dict(
        focal=args.focal, principal_point=args.principal_point, seed=args.seed,
        criterion=args.criterion,
    )  # fmt: skip
    if args.images:
        if len(args.images) != 2:
            raise CLIError(f"give two images (got {len(args.images)})")
        floor = FEATURE_MIN_NOISE_PX if args.min_noise is None else args.min_noise
        a = analyze_images(*args.images, features=args.features, min_noise_px=floor, **kw)
        if args.report:
            from .io import read_image
            from .report import pair_report

            out = pair_report(args.report, a, *(read_image(p) for p in args.images))
            print(f"report: {out}", file=sys.stderr)
    else:
        if args.matches is None:
            raise CLIError("give two images, or the matches with --matches FILE (.csv or .npy)")
        if args.image_size is None:
            raise CLIError("give the image size with --image-size W H")
        x1, x2 = read_matches(args.matches)
        floor = DEFAULT_MIN_NOISE_PX if args.min_noise is None else args.min_noise
        size = args.image_size
        if args.image_size_2 is not None:
            size = [args.image_size, args.image_size_2]
        a = analyze(x1, x2, image_size=size, min_noise_px=floor, **kw)
    d = a.to_dict()
    if args.json:
        _print_json(d)
        return 0
    print(f"{d['input']['matches']} matches, noise {d['noise_px']} px: {d['status']}")
    if d["reason"]:
        print(f"  {d['reason']}")
    s = d["selected"]
    if s:
        print(f"selected {s['form']} ({s['kind']}, {s['dof']} dof, {s['inliers']} inliers, "
              f"rms {s['rms_px']} px): {s['description']}")  # fmt: skip
        print(_matrix_text(s["pattern"]))
        print("cases: " + " ⊕ ".join(s["cases"][:4]) + (" ⊕ ..." if len(s["cases"]) > 4 else ""))
        if s.get("why") and s["why"] != "lowest criterion":
            print(f"  selected first: {s['why']}")
    hf = d.get("h_vs_f")
    if hf:
        par = hf.get("parallax")
        why = ""
        if par:
            why = (f"parallax: {par['matches']} matches off {hf['h']} on {hf['f']}'s epipolar "
                   f"lines, {par['chance']:g} by chance (z {par['z']:g})")  # fmt: skip
            if hf["why"] == "no parallax":
                why += ": a plane's F"
        print(
            f"H or F (an outlier costing both alike): {hf['h']} {hf['h_criterion']}, "
            f"{hf['f']} {hf['f_criterion']}{'; ' + why if why else ''} -> {hf['chosen']}"
        )
    lens = d.get("distortion")
    if lens and lens.get("adopted"):
        print(
            f"lens distortion (division model): lambda {lens['lambda_per_px2']:.4g} / px^2, "
            f"{lens['corner_shift_px']:g} px at the corner; matrices map undistorted pixels"
        )
    if d["input"].get("duplicate_matches"):
        print(f"{d['input']['duplicate_matches']} repeated matches counted once")
    rows = [[r["form"], r["kind"], r["dof"], r["criterion"], r["rms_px"], r["inliers"]]
            for r in d["ranking"]]  # fmt: skip
    print(_table(rows, ["form", "kind", "dof", d["input"]["criterion"], "rms px", "inliers"]))
    if d["parameters"]:
        print(_parameters_text(d["parameters"]))
    return 0


def _cmd_video(args) -> int:
    from .video import analyze_video

    v = analyze_video(
        args.file, pairs=args.pairs, step=args.step, max_frames=args.max_frames,
        focal=args.focal, principal_point=args.principal_point, features=args.features,
        seed=args.seed, cases=not args.no_cases,
    )  # fmt: skip
    if args.report:
        from .report import video_report

        print(f"report: {video_report(args.report, v)}", file=sys.stderr)
    if args.json:
        _print_json(v.to_dict())
        return 0
    t = v.timing
    fps, bare = t["frames_per_s"], t["frames_per_s_without_features"]
    print(f"{v.path}: {v.frames_read} frames read, {len(v.pairs)} pairs, {fps} frames/s "
          f"({bare} without feature extraction)")  # fmt: skip
    if v.bad_frames:
        print(f"  frames that did not decode: {v.bad_frames[:10]}")
    for s in v.segments:
        print(f"  frames {s['frames'][0]}-{s['frames'][1]}: {s['form'] or '-'}  {s['description']}")
    for p in v.pairs:
        if p["kind_of_pair"] == "first-last":
            sel = p["selected"]
            print(f"  first-last {p['frames']}: {sel['form'] if sel else p['status']}"
                  + (f"  {sel['description']}" if sel else f"  {p['reason']}"))  # fmt: skip
    return 0


# ----------------------------------------------------------------------------------- main


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="motionforms",
        description=__doc__.split("\n\n")[0],
        epilog=_EXIT_CODES,
    )
    p.add_argument("--version", action="version", version=f"motionforms {__version__}")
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
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--criterion", choices=["gric", "g-aic"], default=None)
    s.add_argument(
        "--min-noise", type=float, metavar="PX",
        help="floor of the estimated noise level (default 0.75 px for images, 0.25 for matches)",
    )  # fmt: skip
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_analyze)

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
    s.add_argument("--report", metavar="DIR", help="write an HTML report")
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
    s.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    s.add_argument("--no-symbolic", action="store_true", help="skip the symbolic confirmation")
    s.set_defaults(func=_cmd_build)
    return p


def _note_compilation(args) -> None:
    if args.func in (_cmd_analyze, _cmd_video):
        from .estimation.kernels import compiled

        if not compiled():
            print("motionforms: compiling the numerical kernels (first run only, about 15 s)",
                  file=sys.stderr)  # fmt: skip


def _report_error(exc: BaseException, as_json: bool, type_name: str | None = None) -> None:
    """One line on stderr; with ``--json`` also the error as a JSON object on stdout."""
    message = str(exc)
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
    try:
        _note_compilation(args)
        return args.func(args)
    except (CLIError, MotionformsError) as exc:
        _report_error(exc, as_json)
        return 2
    except FileNotFoundError as exc:
        _report_error(exc, as_json)
        return 1
    except BrokenPipeError:  # pragma: no cover - e.g. piping into head
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
