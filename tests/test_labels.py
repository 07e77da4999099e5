import itertools
import random

import pytest

from motionforms.cases import (
    F_CASES,
    H_CASES,
    LabelError,
    complete,
    compress,
    format_case,
    parse_case,
    parse_set,
)
from motionforms.cases.enumeration import H_PERSPECTIVE


def _sample(cs, n, seed=0):
    xs = list(cs)
    return random.Random(seed).sample(xs, n)


@pytest.mark.slow
def test_canonical_round_trip():
    for c in _sample(H_CASES, 300) + _sample(F_CASES, 300):
        assert parse_case(c.label) == c
        assert format_case(parse_case(c.label)) == c.label


@pytest.mark.slow
@pytest.mark.parametrize("style", ["H-table", "F-table"])
def test_table_styles_round_trip(style):
    cases = _sample(H_CASES, 200) if style == "H-table" else _sample(F_CASES, 200)
    for c in cases:
        text = format_case(c, style)
        assert complete(parse_case(text)) == complete(c), text


def test_paper_variants():
    # the F table leaves out p, b, B, r, W, T, D; the H table prints T1t13 and leaves out s, r, W, D
    c = complete(parse_case("g1f1s1c1t1R1u24Z3a2"))
    assert c.label == "p3g1f1s1b1B1c1R1r1a2u1W3T2t1D3Z3"
    h = complete(parse_case("p3g1f1b1B1c1T1t13R2u9Z3a2"))
    assert h.label == "p3g1f1s1b1B1c1R2r1a2u9W3T1t1D3Z3"
    para = complete(parse_case("p2g1f1b2B1c1T1t13R2u11Z3a2"))
    assert para["W"] == 2 and para["D"] == 2
    assert format_case(h, "H-table") == "p3g1f1b1B1c1T1t13R2u9Z3a2"


def test_brackets_and_unions():
    s = parse_set("p3g1f[1;2]b1B1c[1;2]T1t13R1u4Z3a2 ⊕ p3g2f1b1B1c[1-3]T1t13R1u4Z3a2")
    assert len(s) == 4 + 3
    assert len(parse_set("u[10-12;14-16]")) == 6
    assert len(parse_set("R[3-4]u[9,13]")) == 4
    assert len(parse_set("g1 + g2 | g3")) == 3


@pytest.mark.slow
def test_compress_round_trip():
    for cases in [list(H_PERSPECTIVE), _sample(F_CASES, 500, 1), _sample(H_CASES, 50, 2)]:
        text = compress(cases)
        assert set(parse_set(text)) == set(cases)
        assert compress(list(parse_set(text))) == text  # deterministic and stable
    # H_PERSPECTIVE is three products in Appendix C: compress finds exactly three terms
    assert len(compress(list(H_PERSPECTIVE)).split(" ⊕ ")) == 3


@pytest.mark.parametrize(
    "bad, part",
    [
        ("p3g4f1c1R1", "g4"),
        ("p3g1U1f1", "'U'"),
        ("g1f1s1c1t5R1u24Z3a2g2", "'g' given twice"),
        ("p3g[1-]f1", "1-"),
        ("p3g[]f1", "empty brackets"),
        ("p3g[3-1]f1", "reversed range"),
        ("p3g1f1c1T2t13R1", "t13"),
        ("p3g1f1R1", "missing family 'c'"),
        ("g1f1s1c1R2t1", "axis"),
        ("g1 f1 ?", "'?'"),
        ("", "empty"),
    ],
)
def test_bad_labels_name_the_bad_part(bad, part):
    with pytest.raises(LabelError) as exc:
        complete(parse_case(bad))
    assert part in str(exc.value)


def test_parse_case_rejects_sets():
    with pytest.raises(LabelError, match="names 2 cases"):
        parse_case("g[1;2]")


def test_all_families_present_after_complete():
    for c in itertools.islice(iter(F_CASES), 10):
        assert None not in complete(c).values
