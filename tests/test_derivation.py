"""The derivation against closed forms and against independent numeric models."""

import numpy as np
import pytest
import sympy as sp

from motionforms.cases import complete, parse_case
from motionforms.derivation import (
    Incompatible,
    derive,
    det_is_zero,
    parse_pattern,
    pattern_tokens,
    semantics,
    symbolic_entries,
)
from motionforms.derivation.matrices import displacement_branches
from physics import camera, fundamental, homography, numeric_pattern, rotation


def derived_pattern(label, kind, reading="printed"):
    sem = semantics(complete(parse_case(label)), kind, reading)
    (d,), failed = derive([sem], symbolic=True, workers=1)
    assert not failed
    return " ".join(pattern_tokens(d.patterns[0])) if d.compatible else None


def test_null_rotation_x_translation_is_f1():
    # F = [t]x with t = (1, 0, 0): [0 0 0; 0 0 -1; 0 1 0] (issue; F1 of the papers)
    sem = semantics(complete(parse_case("g1f1s1c1t1R1u24Z3a2")), "F")
    m = sp.Matrix(3, 3, symbolic_entries(sem))
    assert m == sp.Matrix([[0, 0, 0], [0, 0, -1], [0, 1, 0]]) or -m == sp.Matrix(
        [[0, 0, 0], [0, 0, -1], [0, 1, 0]]
    )
    assert derived_pattern("g1f1s1c1t1R1u24Z3a2", "F") == "0 0 0 0 0 x6 0 -x6 0"


def test_rotation_about_optical_axis_first_order_is_h51():
    # H = A R A^-1, R = I + th [e_z]x, A = [[1,0,u0],[0,1,v0],[0,0,1]]:
    # [[1, -th, th v0], [th, 1, -th u0], [0, 0, 1]] -> H51 [x1 x2 x3; -x2 x1 x6; 0 0 x1]
    sem = semantics(complete(parse_case("p3g1f1b1B1c2T1t13R2u9Z3a2")), "H")
    th, u0, v0 = sp.symbols("th u0 v0")
    assert sp.Matrix(3, 3, symbolic_entries(sem)) == sp.Matrix(
        [[1, -th, th * v0], [th, 1, -th * u0], [0, 0, 1]]
    )
    assert derived_pattern("p3g1f1b1B1c2T1t13R2u9Z3a2", "H") == "x1 x2 x3 -x2 x1 x6 0 0 x1"


def test_paper_f59_example():
    # x-translation, small pan, auto-focus: the paper's F59 [0 0 0; x4 x5 x6; 0 -x6 x9]
    assert derived_pattern("g1f2s1c1t1R2u19Z2a2", "F", "paper") == "0 0 0 x4 x5 x6 0 -x6 x9"
    # as printed, Z2 is a screw, which forces the axis onto x: a smaller form
    assert derived_pattern("g1f2s1c1t1R2u19Z2a2", "F") == "0 0 0 0 x5 x6 0 -x6 x9"


def test_zoom_and_exact_rotation():
    assert derived_pattern("p3g1f3b1B1c1T1t13R1u4Z3a2", "H") == "x1 0 0 0 x1 0 0 0 x9"
    assert derived_pattern("p3g1f1b1B1c1T1t13R4u9Z3a2", "H") == "x1 x2 0 -x2 x1 0 0 0 x9"


def test_h_table_reading_of_s1_and_quarter_turn():
    # H6 of the CVIU table only arises with alpha_u = 1 (the table's s1)
    assert derived_pattern("p1g1f3b1B1c1T1t13R1u4Z3a2", "H", "paper") == "x1 0 0 0 x5 0 0 0 x1"
    # H40: the table's quarter turn keeps cos(theta) free
    assert (
        derived_pattern("p3g2f1b1B1c1T1t13R4u21Z3a1", "H", "paper") == "x1 x2 -x2 0 x5 x6 0 -x6 x5"
    )
    assert derived_pattern("p3g2f1b1B1c1T1t13R4u21Z3a1", "H") == "x1 x2 -x2 0 0 x1 0 -x1 0"


@pytest.mark.parametrize(
    "R, u, t, Z",
    [
        (2, 9, 1, "screw"),
        (2, 17, 1, "perpendicular"),
        (3, 2, 4, "screw"),
        (2, 10, 9, "perpendicular"),
    ],
)
def test_incompatible_cases(R, u, t, Z):
    # t = x-axis cannot be parallel to the z-axis; t = x is never orthogonal to the x-axis;
    # t0 = 1 but u0 = 0 forbids t // u; t = z with u = (0, uy, 1) gives uy*0 + 1 = 0
    with pytest.raises(Incompatible):
        displacement_branches(R, u, t, Z)


def test_reducible_constraint_gives_two_components():
    # u10 = (0, uy, 1), t3 = (1, ty, 0): t . u = ty uy = 0 -> ty = 0 or uy = 0
    assert len(displacement_branches(2, 10, 3, "perpendicular")) == 2


def test_det_flag():
    assert det_is_zero(parse_pattern("0 0 0 0 0 x6 0 -x6 0"))
    assert det_is_zero(parse_pattern("0 0 0 x4 x5 x6 0 -x6 x9"))  # F59: first row null
    assert not det_is_zero(parse_pattern("x1 x2 x3 x4 x5 x6 x7 x8 x1"))  # F188
    assert not det_is_zero(parse_pattern("x1 x2 x3 x4 x5 x6 x7 x8 x9"))


NUMERIC_F = [
    # label, g f s c, R order, axis, t, quarter
    ("g1f1s1c1t1R1u24Z3a2", (1, 1, 1, 1), 1, None, (1, 0, 0)),
    ("g1f3s1c1t1R1u24Z3a2", (1, 3, 1, 1), 1, None, (1, 0, 0)),
    ("g1f1s2c1t5R1u24Z3a2", (1, 1, 2, 1), 1, None, (0, 1, 0)),
    ("g2f2s1c2t4R2u9Z3a2", (2, 2, 1, 2), 2, (0, 0, 1), (1, 0.3, -0.7)),
    ("g1f2s3c1t9R3u1Z3a2", (1, 2, 3, 1), 3, (0, 1, 0), (0, 0, 1)),
    ("g3f3s2c3t12R4u12Z3a2", (3, 3, 2, 3), 4, (0.2, -0.4, 1), (0.5, 0.1, 1)),
    ("g1f2s1c2t1R4u17Z2a2", (1, 2, 1, 2), 4, (1, 0, 0), (1, 0, 0)),
]


def assert_numeric_model_has_the_form(label, kind, draw, seed):
    """Two random draws of the numeric model give one pattern, the derived form's."""
    rng = np.random.default_rng(seed)
    pats = {tuple(numeric_pattern(draw(rng))) for _ in range(2)}
    assert len(pats) == 1
    assert derived_pattern(label, kind) == " ".join(pattern_tokens(pats.pop()))


@pytest.mark.parametrize("label, intr, order, axis, t", NUMERIC_F)
def test_f_forms_against_numeric_model(label, intr, order, axis, t):
    def draw(rng):
        A1, A2 = camera(rng, *intr)
        R = rotation(order, axis if axis else (0, 1, 0), rng.uniform(0.1, 0.5))
        return fundamental(A1, A2, R, np.array(t, float))

    assert_numeric_model_has_the_form(label, "F", draw, 7)


NUMERIC_H = [
    ("p3g1f1b1B1c2T1t13R2u9Z3a2", (1, 1, 1, 2), 2, (0, 0, 1), False),
    ("p3g1f2b1B1c1T1t13R4u1Z3a2", (1, 2, 1, 1), 4, (0, 1, 0), False),
    ("p3g2f3b1B1c2T1t13R3u17Z3a2", (2, 3, 1, 2), 3, (1, 0, 0), False),
    ("p3g1f1b1B1c1T1t13R4u9Z3a1", (1, 1, 1, 1), 4, (0, 0, 1), True),
    ("p3g3f3b1B1c3T1t13R4u4Z3a2", (3, 3, 1, 3), 4, (0.3, 1, -0.2), False),
]


@pytest.mark.parametrize("label, intr, order, axis, quarter", NUMERIC_H)
def test_h_forms_against_numeric_model(label, intr, order, axis, quarter):
    def draw(rng):
        A1, A2 = camera(rng, *intr)
        return homography(A1, A2, rotation(order, axis, rng.uniform(0.1, 0.5), quarter=quarter))

    assert_numeric_model_has_the_form(label, "H", draw, 11)
