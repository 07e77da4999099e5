"""The enumeration of Appendix C (CVIU paper), written in the papers' own notation.

The sets are parsed by :mod:`motionforms.cases.labels`, so the counts below follow from the text
of Appendix C and nothing else:

* intrinsic 117 x extrinsic 21709 = 2 539 953 cases;
* homographic: 351 orthographic + 18 360 para-perspective + 2 619 perspective = 21 330;
* fundamental (perspective): 27 x 2 676 = 72 252.

Our reading where the text is ambiguous (see docs/catalog-vs-paper.md):

* Appendix C prints ``s2`` in the 117 intrinsic cases although section 3.4 assumes the ratio
  alpha_u / alpha_v constant (s1) and the homographic sets use s1; the count is the same, we
  use s1.
* The RAS paper counts 216 756 = 81 x 2 676 fundamental cases, i.e. s1, s2 and an s3 its
  Table 1 does not define. Its F table has examples with s2. The catalog derives F for
  s[1-3], reading s3 as "alpha_u = k alpha_v with k constant and unknown" (the missing middle
  of known / constant / free); the s1 part is Appendix C's 72 252.
"""

from __future__ import annotations

from .labels import CaseSet, parse_set

__all__ = [
    "INTRINSIC",
    "EXTRINSIC",
    "ALL_CASES",
    "H_ORTHOGRAPHIC",
    "H_PARA_PERSPECTIVE",
    "H_PERSPECTIVE",
    "H_CASES",
    "F_CASES",
    "F_CASES_APPENDIX_C",
    "counts",
]


def _u(*terms: str) -> CaseSet:
    return parse_set(" ⊕ ".join(terms))


INTRINSIC = _u(
    "p1g1f[1-3]s1b1B1c[1-3]",
    "p2g1f[1-3]s1b[1-3]B[1-3]c[1-3]",
    "p3g[1-3]f[1-3]s1b1B1c[1-3]",
)

EXTRINSIC = _u(
    "R1r1a2u1W3T1t1D3Z3",
    "R1r1a2u1W3T2t[1-12]D[1-3]Z3",
    "R[2-3]r1a2u[1-24]W[1-3]T1t1D3Z3",
    "R[2-3]r1a2u[1-24]W[1-3]T2t[1-12]D[1-3]Z[1-3]",
    "R4r1a[1-2]u[1-24]W[1-3]T1t1D3Z3",
    "R4r1a1u[1-24]W[1-3]T2t[4;8;12]D2Z[1-3]",
    "R4r1a2u[1-24]W[1-3]T2t[1-12]D[1;3]Z[1-3]",
)

ALL_CASES = INTRINSIC * EXTRINSIC

_MVT_ORTHO = _u(
    "R1r1a2u1W3T1t1D3Z3",
    "R1r1a2u1W3T2t[1;3;5;7]D3Z3",
    "R[2-3]r1a2u[9;13]W3T1t1D3Z3",
    "R[2-3]r1a2u[9;13]W3T2t[1;3;5;7]D3Z3",
    "R4r1a[1-2]u[9;13]W3T1t1D3Z3",
    "R4r1a1u[9;13]W3T2t12D3Z3",
    "R4r1a2u[9;13]W3T2t[1;3;5;7]D3Z3",
)

_MVT_PARA = _u(
    "R[2-3]r1a2u[10-12;14-16]W2T1t1D2Z3",
    "R[2-3]r1a2u[10-12;14-16]W2T2t[10-12]D2Z2",
    "R[2-3]r1a2u[10-12;14-16]W2T2t[1-12]D2Z[1;3]",
    "R4r1a[1-2]u[10-12;14-16]W2T1t1D2Z3",
    "R4r1a1u[10-12;14-16]W2T2t[10-12]D2Z2",
    "R4r1a2u[10-12;14-16]W2T2t[1-12]D2Z[1;3]",
)

_MVT_PERSP_H = _u(
    "R1r1a2u1W3T1t1D3Z3",
    "R[2-3]r1a2u[1-24]W3T1t1D3Z3",
    "R4r1a[1-2]u[1-24]W3T1t1D3Z3",
)

_MVT_PERSP_F = _u(
    "R1r1a2u1W3T2t[1-12]D3Z3",
    "R[2-3]r1a2u[1-24]W3T2t[1-12]D3Z[1-3]",
    "R4r1a1u[1-24]W3T2t[4;8;12]D3Z2",
    "R4r1a2u[1-24]W3T2t[1-12]D3Z[1-3]",
)

H_ORTHOGRAPHIC = parse_set("p1g1f[1-3]s1b1B1c[1-3]") * _MVT_ORTHO
H_PARA_PERSPECTIVE = parse_set("p2g1f[1-3]s1b[2-3]B[1-2]c[1-3]") * _MVT_PARA
H_PERSPECTIVE = parse_set("p3g[1-3]f[1-3]s1b1B1c[1-3]") * _MVT_PERSP_H
H_CASES = H_ORTHOGRAPHIC | H_PARA_PERSPECTIVE | H_PERSPECTIVE

F_CASES_APPENDIX_C = parse_set("p3g[1-3]f[1-3]s1b1B1c[1-3]") * _MVT_PERSP_F
F_CASES = parse_set("p3g[1-3]f[1-3]s[1-3]b1B1c[1-3]") * _MVT_PERSP_F


def counts() -> dict:
    """The counts of Appendix C, computed from the sets above."""
    return {
        "intrinsic": len(INTRINSIC),
        "extrinsic": len(EXTRINSIC),
        "total": len(ALL_CASES),
        "fundamental": len(F_CASES_APPENDIX_C),
        "fundamental_derived": len(F_CASES),
        "homographic": {
            "orthographic": len(H_ORTHOGRAPHIC),
            "para-perspective": len(H_PARA_PERSPECTIVE),
            "perspective": len(H_PERSPECTIVE),
            "total": len(H_CASES),
        },
    }
