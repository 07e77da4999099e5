"""The commands (``catalog stats|forms|form|case|build``, ``analyze``, ``video``): each reads
its arguments, calls the Python API and prints with :mod:`.text`."""

from __future__ import annotations

import sys

from .errors import CLIError
from .text import _matrix_text, _parameters_text, _print_json, _table


def _cmd_stats(args) -> int:
    from .. import catalog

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
    from .. import catalog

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
    from .. import catalog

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
    from .. import catalog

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
    from ..catalog import build as b
    from ..catalog import store
    from ..progress import progress_bar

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
    from ..analysis import DEFAULT_MIN_NOISE_PX, FEATURE_MIN_NOISE_PX, analyze, analyze_images
    from ..io import read_matches
    from ..options import AnalyzeOptions, LimitOptions, PlausibilityOptions

    if args.example:
        from importlib import resources

        ex = resources.files("motionforms.examples")
        args.images = [str(ex / "aloeL.jpg"), str(ex / "aloeR.jpg")]
    if args.images and args.matches:
        raise CLIError("give either two images or --matches FILE, not both")
    limits = LimitOptions(max_matches=args.max_matches, max_pixels=args.max_pixels)
    kw = dict(
        focal=args.focal, principal_point=args.principal_point, seed=args.seed,
        criterion=args.criterion, lens=args.lens, options=AnalyzeOptions(
            limits=limits, plausibility=PlausibilityOptions(centre_std=args.centre_std)),
    )  # fmt: skip
    if args.images:
        if len(args.images) != 2:
            raise CLIError(f"give two images (got {len(args.images)})")
        floor = FEATURE_MIN_NOISE_PX if args.min_noise is None else args.min_noise
        a = analyze_images(*args.images, features=args.features, min_noise_px=floor, **kw)
        if args.report:
            from ..io import read_image
            from ..report import pair_report

            imgs = (read_image(p, max_pixels=args.max_pixels) for p in args.images)
            out = pair_report(args.report, a, *imgs)
            print(f"report: {out}", file=sys.stderr)
    else:
        if args.matches is None:
            raise CLIError("give two images, or the matches with --matches FILE (.csv or .npy)")
        if args.image_size is None:
            raise CLIError("give the image size with --image-size W H")
        x1, x2 = read_matches(args.matches, max_matches=args.max_matches)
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
        if s.get("also"):
            print(f"  or: {s['also']}")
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
            elif hf["why"] == "planar":
                why += ", but most of the F's inliers are on the H's plane"
            elif hf["chosen"] == "H" and par.get("significant"):
                why += (", beyond chance: the scene may be 3-D, the criterion prefers the "
                        "plane that most matches lie on")  # fmt: skip
        print(
            f"H or F (an outlier costing both alike): {hf['h']} {hf['h_criterion']}, "
            f"{hf['f']} {hf['f_criterion']}{'; ' + why if why else ''} -> {hf['chosen']}"
        )
    lens = d.get("distortion")
    if lens and (lens.get("adopted") or lens.get("given")):
        how = ", found through the forms" if lens.get("found_by") == "forms" else ""
        how = ", given" if lens.get("given") else how
        print(
            f"lens distortion (division model{how}): lambda {lens['lambda_per_px2']:.4g} / px^2, "
            f"{lens['corner_shift_px']:g} px at the corner; matrices map undistorted pixels"
        )
    elif lens and lens.get("f_criterion_undistorted"):
        before, after = lens["f_criterion_undistorted"]
        print(
            f"no lens model: the H's division model makes the F fit worse (criterion {before} "
            f"-> {after}), so it fitted the scene's depth, not a lens"
        )
    if d["input"].get("duplicate_matches"):
        print(f"{d['input']['duplicate_matches']} repeated matches counted once")
    shared = d["input"].get("shared_points")
    if shared:
        print(
            f"{shared['matches']} matches share their point in one image with another (up to "
            f"{shared['largest_group']} on one point): at most one match of a point is right, "
            "and a model is credited with one"
        )
    rows = [[r["form"], r["kind"], r["dof"], r["criterion"], r["rms_px"], r["inliers"]]
            for r in d["ranking"]]  # fmt: skip
    print(_table(rows, ["form", "kind", "dof", d["input"]["criterion"], "rms px", "inliers"]))
    if d["parameters"]:
        print(_parameters_text(d["parameters"]))
    return 0


def _cmd_lens(args) -> int:
    from ..analysis import FEATURE_MIN_NOISE_PX, estimate_lens
    from ..io import match_images
    from ..options import LimitOptions

    if len(args.images) < 2 or len(args.images) % 2:
        raise CLIError(f"give pairs of images, A1 B1 A2 B2 ... (got {len(args.images)})")
    limits = LimitOptions(max_pixels=args.max_pixels)
    pairs, size = [], None
    for a, b in zip(args.images[::2], args.images[1::2]):
        x1, x2, sizes = match_images(a, b, method=args.features, both_sizes=True, limits=limits)
        if size is not None and tuple(sizes) != size:
            raise CLIError(f"{a}, {b}: {sizes} px, the first pair's {size}: one camera's images")
        size = tuple(sizes)
        pairs.append((x1, x2))
    lens = estimate_lens(pairs, image_size=size, seed=args.seed,
                         min_noise_px=FEATURE_MIN_NOISE_PX)  # fmt: skip
    d = lens.to_dict()
    if args.json:
        _print_json(d)
        return 0
    n = len(pairs)
    if lens.adopted:
        lam = f"{lens.lambda_per_px2:.4g}"
        print(f"lens (division model, {n} pairs): lambda {lam} +- "
              f"{lens.lambda_per_px2_std:.2g} / px^2; give it as --lens={lam}")  # fmt: skip
    else:
        print(f"no lens: over the {n} pairs none explains the matches better than no lens by "
              "its parameter's penalty")  # fmt: skip
    return 0


def _cmd_video(args) -> int:
    from ..options import AnalyzeOptions, LimitOptions, VideoOptions
    from ..video import analyze_video

    limits = LimitOptions(max_pixels=args.max_pixels)
    v = analyze_video(
        args.file, pairs=args.pairs, step=args.step, max_frames=args.max_frames,
        focal=args.focal, principal_point=args.principal_point, features=args.features,
        seed=args.seed, cases=not args.no_cases, lens=args.lens,
        options=VideoOptions(analysis=AnalyzeOptions(limits=limits)),
    )  # fmt: skip
    if args.report:
        from ..report import video_report

        print(f"report: {video_report(args.report, v)}", file=sys.stderr)
    if args.json:
        _print_json(v.to_dict())
        return 0
    t = v.timing
    f = v.focal
    std = f" +- {f['std_px']}" if f.get("std_px") is not None else ""
    source = f["source"]
    if source == "assumed":  # no turn to estimate it from: pan and tilt angles scale with it
        source = "assumed: the image diagonal; angles uncertain"
    print(f"{v.path}: {v.frames_read} frames read, {t['frames_per_s']} frames/s; focal "
          f"{f['value_px']}{std} px ({source})")  # fmt: skip
    if v.bad_frames:
        print(f"  frames that did not decode: {v.bad_frames[:10]}")
    if v.lens:
        how = {"given": "given", "rotations": "found by the clip's turns"}[v.lens["source"]]
        print(f"  lens (division model, {how}): lambda {v.lens['lambda_per_px2']:.4g} / px^2; "
              "every track undistorted")  # fmt: skip
    print(v.summary())
    for s in v.segments:
        form = f"{s['form']} ({s['description']})" if s["form"] else "no form"
        print(f"  frames {s['frames'][0]}-{s['frames'][1]}: {', '.join(s['primitives']) or '-'}"
              f"; key pairs: {form}")  # fmt: skip
    for p in v.pairs:
        if p["kind_of_pair"] == "first-last":
            sel = p["selected"]
            print(f"  first-last {p['frames']}: {sel['form'] if sel else p['status']}"
                  + (f"  {sel['description']}" if sel else f"  {p['reason']}"))  # fmt: skip
    return 0


# ----------------------------------------------------------------------------------- main
