"""Form descriptions: every claim of a form's description holds for each of its cases.

The claims are checked against the cases as the catalog stores them (one scan of its case
table), family by family, not against expected strings: "no translation" means T1 in every
case, "first-order rotation about the x-axis" R2 and an axis family along x, and so on.
"""

import re
from collections import defaultdict

import pytest

from motionforms import catalog
from motionforms.cases.describe import describe
from motionforms.cases.families import axis_spec, translation_spec
from motionforms.cases.labels import Case, parse_set
from motionforms.catalog import store
from motionforms.derivation.semantics import H_PAPER_AXIS, H_PAPER_TRANSLATION, semantics

_AXIS = {"x-axis": 0, "y-axis": 1, "optical axis (z)": 2}
_ONE_FAMILY = {
    "orthographic projection": ("p", 1), "para-perspective projection": ("p", 2),
    "perspective projection": ("p", 3),
    "zero skew": ("g", 1), "constant skew": ("g", 2), "free skew": ("g", 3),
    "unit aspect": ("s", 1), "alpha_u = 1": ("s", 1), "free alpha_u": ("s", 2),
    "constant unknown aspect": ("s", 3),
    "focal known": ("f", 1), "constant focal": ("f", 2), "free focal": ("f", 3),
    "principal point known": ("c", 1), "constant principal point": ("c", 2),
    "free principal point": ("c", 3),
    "no rotation": ("R", 1), "no translation": ("T", 1),
    "axis orthogonal to a known direction": ("W", 1), "axis along a known direction": ("W", 2),
    "translation orthogonal to a known direction": ("D", 1),
    "translation along a known direction": ("D", 2),
}  # fmt: skip
_PARA = {
    "beta_v null": ("b", 1), "beta_v constant": ("b", 2), "beta_v free": ("b", 3),
    "beta_u = beta_v": ("B", 1), "beta_u / beta_v constant": ("B", 2), "beta_u free": ("B", 3),
}  # fmt: skip


def _axis_claim(text):
    if text == "a general axis":
        return lambda c: axis_spec(c["u"])[2] == ()
    m = re.fullmatch(r"the (.*)", text)
    if m:
        k = _AXIS[m[1]]
        return lambda c: len(axis_spec(c["u"])[2]) == 2 and axis_spec(c["u"])[0] == k
    k = _AXIS[re.fullmatch(r"an axis orthogonal to the (.*)", text)[1]]
    return lambda c: k in axis_spec(c["u"])[2]


def _claim(phrase: str, reading: str, kind: str):
    """The phrase as a predicate on a case (with the H table's labels already exchanged)."""
    if phrase in ("alpha_u = 1", "unit aspect"):  # s1 under the H table's reading, or not
        assert (phrase == "alpha_u = 1") == (reading == "paper" and kind == "H"), phrase
    if phrase in _ONE_FAMILY:
        f, v = _ONE_FAMILY[phrase]
        return lambda c: c[f] == v
    if phrase in _PARA:
        f, v = _PARA[phrase]
        return lambda c: c["p"] == 2 and c[f] == v
    if phrase == "axis along the gaze direction":
        return lambda c: c["p"] == 2 and c["W"] == 2
    relation = {"translation orthogonal to the rotation axis": "perpendicular",
                "screw motion (translation along the axis)": "screw"}.get(phrase)  # fmt: skip
    if relation:
        return lambda c: semantics(c, kind, reading).displacement.Z == relation
    if phrase == "translation":
        return lambda c: c["T"] == 2
    if phrase == "general translation":
        return lambda c: c["T"] == 2 and translation_spec(c["t"])[1] == ()
    m = re.fullmatch(r"translation along the (.*)", phrase)
    if m:
        k = _AXIS[m[1]]
        return lambda c: (c["T"] == 2 and len(translation_spec(c["t"])[1]) == 2
                          and translation_spec(c["t"])[0] == k)  # fmt: skip
    m = re.fullmatch(r"translation orthogonal to the (.*)", phrase)
    if m:
        k = _AXIS[m[1]]
        return lambda c: c["T"] == 2 and k in translation_spec(c["t"])[1]
    m = re.fullmatch(
        r"(first-order |second-order |quarter-turn )?rotation( \(inexact\))?(?: about (.*))?",
        phrase,
    )
    if m:
        models = {"first-order ": {2}, "second-order ": {3}, "quarter-turn ": {4}}.get(m[1])
        quarter = m[1] == "quarter-turn "
        assert not m[2] or (quarter and reading == "paper" and kind == "H"), phrase
        axis = _axis_claim(m[3]) if m[3] else (lambda c: True)
        return lambda c: (c["R"] in (models or {2, 3, 4}) and (not quarter or c["a"] == 1)
                          and axis(c))  # fmt: skip
    raise AssertionError(f"a phrase this test does not know: {phrase!r}")


def _read_as(c: Case, reading: str, kind: str) -> Case:
    if reading == "paper" and kind == "H":
        return c.replace(
            u=H_PAPER_AXIS.get(c["u"], c["u"]), t=H_PAPER_TRANSLATION.get(c["t"], c["t"])
        )
    return c


def _check(text: str, cases, reading: str, kind: str) -> list[str]:
    wrong = []
    for phrase in text.split("; ") if text else []:
        holds = _claim(phrase, reading, kind)
        bad = [c for c in cases if not holds(_read_as(c, reading, kind))]
        if bad:
            wrong.append(f"{phrase!r}: false for {len(bad)} of {len(cases)}, e.g. {bad[0].label}")
    return wrong


@pytest.fixture(scope="module")
def cases_by_form():
    """{(form id, reading): [cases]} from one scan of the catalog's case table."""
    cols = ", ".join(store.FAMILY_COLUMNS.values())
    q = f"SELECT {cols}, kind, form, form_b, paper_form, paper_form_b FROM case_forms"
    out = defaultdict(list)
    n = len(store.FAMILY_COLUMNS)
    for r in catalog._con().execute(q):
        c = Case(tuple(r[:n]))
        for reading, numbers in (("printed", r[n + 1 : n + 3]), ("paper", r[n + 3 : n + 5])):
            for k in numbers:
                if k is not None:
                    out[(f"{r[n]}{k}", reading)].append(c)
    return out


@pytest.mark.slow
def test_form_descriptions_hold_for_every_case(cases_by_form):
    wrong = []
    for f in catalog.forms():
        reading = "printed" if f.cases else "paper"
        cases = cases_by_form[(f.id, reading)]
        assert len(cases) == (f.case_count if f.cases else f.paper_case_count), f.id
        wrong += [f"{f.id} ({reading}) {w}" for w in _check(f.common, cases, reading, f.kind)]
        assert f.description.endswith(f.common)
        if f.general:  # the general form is named, and for H the plane it also is
            assert f.description.startswith(
                "general homography" if f.kind == "H" else "general fundamental matrix"
            )
            assert f.kind == "F" or "a plane seen from two views" in f.description
        else:
            assert f.description == f.common
    assert not wrong, "\n".join(wrong[:20])
    assert sum(f.general for f in catalog.forms()) == 2


@pytest.mark.slow
def test_term_descriptions_hold_for_their_cases(cases_by_form):
    """Each compressed term of a form, under both readings, and each term's cases are the
    form's (the terms are what the descriptions are computed from)."""
    wrong = []
    for f in catalog.forms():
        for paper in (False, True):
            reading = "paper" if paper else "printed"
            seen = set()
            for t in f.descriptions(paper):
                cases = list(parse_set(t["cases"]))
                seen.update(cases)
                wrong += [f"{f.id} {t['cases']} ({reading}) {w}"
                          for w in _check(t["description"], cases, reading, f.kind)]  # fmt: skip
            assert seen == set(cases_by_form[(f.id, reading)]), (f.id, reading)
    assert not wrong, "\n".join(wrong[:20])


@pytest.mark.slow
def test_case_descriptions_hold(cases_by_form):
    """describe() of single cases: the first and last case of every form, both readings."""
    wrong = []
    for (fid, reading), cases in cases_by_form.items():
        kind = fid[0]
        for c in cases[:1] + cases[-1:]:
            wrong += [f"{c.label} ({reading}) {w}" for w in
                      _check(describe(c, reading, kind), [c], reading, kind)]  # fmt: skip
    assert not wrong, "\n".join(wrong[:20])


def test_general_h_is_described_as_a_plane_or_its_rotations():
    d = catalog.form("H108").description
    assert d.startswith("general homography") and "a plane seen from two views" in d
    # its catalogued cases are a camera turning about its centre: the claim is derived
    h108 = catalog.cases_of("H108")
    assert all(c["T"] == 1 for c in h108) and "no translation" in catalog.form("H108").common


def test_a_particular_h_says_a_plane_gives_it_too():
    """Every particular H form's cases are rotations or affine cameras, yet a plane under some
    motion gives its pattern too (H = K2 (R + t n' / d) K1^-1 spans every homography): the
    selected form says so beside its cases; the general H's description says it already, and
    no F is a plane's."""
    hs = [f for f in catalog.forms() if f.kind == "H"]
    assert all(f.also and "plane" in f.also for f in hs if not f.general)
    assert catalog.form("H108").also is None
    assert all(f.also is None for f in catalog.forms() if f.kind == "F")


def test_a_plane_analysed_as_a_particular_h_is_said_to_be_one_possibly(tmp_path):
    """A plane seen under a general motion whose homography happens to be affine (the plane
    parallel to both image planes: H31 = H32 = 0) selects a particular form whose cases are
    rotations; the output says a plane gives it too (text and JSON)."""
    import numpy as np

    from motionforms import analyze
    from motionforms.cli import main

    rng = np.random.default_rng(0)
    x1 = rng.uniform([0, 0], [640, 480], (300, 2))
    A = np.array([[0.9, 0.05, 30.0], [-0.04, 1.1, -12.0], [0.0, 0.0, 1.0]])
    x2 = (np.c_[x1, np.ones(300)] @ A.T)[:, :2] + rng.normal(0, 0.5, (300, 2))
    a = analyze(x1, x2, image_size=(640, 480), cases=False)
    d = a.to_dict()["selected"]
    assert d["kind"] == "H" and d["form"] != "H108" and "plane" in d["also"]
    f = tmp_path / "m.npy"
    np.save(f, np.c_[x1, x2])
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["analyze", "--matches", str(f), "--image-size", "640", "480"]) == 0
    assert "  or: a plane seen from two views" in out.getvalue()
