"""Appendix C's counts, computed from its case sets as printed (the paper states the numbers)."""

import pytest

from motionforms.cases import counts
from motionforms.cases.enumeration import ALL_CASES, F_CASES, H_CASES


def test_appendix_c_counts():
    c = counts()
    assert c["intrinsic"] == 117
    assert c["extrinsic"] == 21709
    assert c["total"] == 2539953
    assert c["homographic"] == {
        "orthographic": 351,
        "para-perspective": 18360,
        "perspective": 2619,
        "total": 21330,
    }
    assert c["fundamental"] == 72252 == 27 * 2676
    # the RAS paper's count, 81 x 2676, with s[1-3]
    assert c["fundamental_derived"] == 216756 == 81 * 2676


@pytest.mark.slow
def test_sets_have_no_duplicates():
    assert len(set(H_CASES)) == len(H_CASES)
    assert len(set(F_CASES)) == len(F_CASES)


@pytest.mark.slow
def test_homographic_and_fundamental_cases_are_enumerated():
    # H and F (s1) cases are among the 2 539 953, up to the W/D labels of para-perspective
    for c in list(F_CASES)[::997]:
        if c["s"] == 1 and c["a"] == 2:
            assert c in ALL_CASES
    for c in list(H_CASES)[::97]:
        if c["p"] != 2:
            assert c in ALL_CASES
