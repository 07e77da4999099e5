"""Which cases of a form are candidates, grouped by parameterisation, in which order.

A form's cases are grouped by what their matrices mean (:class:`Semantics`: cases with the
same one share a parameterisation); the groups are tried simplest first (fewest parameters,
read off the labels), and for a general form its common camera models first.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .. import catalog
from ..cases.labels import Case
from ..derivation.semantics import Semantics, semantics
from . import store

__all__ = [
    "candidates",
    "common_candidates",
    "common_key",
    "form_of_kind",
    "forms_of",
    "ordered",
    "ordered_after",
    "ordered_head",
    "parameter_count",
    "reading_and_count",
]

Group = tuple[Semantics, list[Case]]

_LEVEL = {1: 0, 2: 1, 3: 2}


def parameter_count(case: Case) -> int:
    """About how many parameters the matrix of a case (as printed) has, read off its labels with
    no algebra: used only to try the simplest parameterisations first."""
    from ..cases.families import axis_spec, translation_spec

    g = case.as_dict()
    n = _LEVEL[g["g"]] + _LEVEL[g["f"]] + {1: 0, 2: 2, 3: 1}[g["s"]] + 2 * _LEVEL[g["c"]]
    if g["p"] == 2:  # only the second frame's beta enters H (its third column is dropped in A1)
        n += (g["b"] != 1) + (g["B"] != 1)
    nt, tz = 0, ()
    if g["T"] == 2:
        _, tz = translation_spec(g["t"])
        nt = 2 - len(tz)
    if g["R"] == 1:
        return n + nt
    _, _, uz = axis_spec(g["u"])
    nu = 2 - len(uz)
    if g["a"] == 1:
        return n + nu  # the unit axis; a screw's translation follows it
    if g["T"] == 2 and g["Z"] == 2:
        return n + 1 + max(nu - sum(1 for k in tz if k not in uz), 0)
    if g["T"] == 2 and g["Z"] == 1:
        return n + 1 + max(nu + nt - 1, 0)
    return n + 1 + nu + nt


def forms_of(label: str) -> tuple[str, ...]:
    """The forms a case label generates (none for a label that is not a case)."""
    try:
        return catalog.case(label).forms
    except (KeyError, ValueError):
        return ()


def form_of_kind(label: str, kind: str) -> str | None:
    """The (first) form of that kind that the case generates, or None."""
    return next((f for f in catalog.case(label).forms if catalog.form(f).kind == kind), None)


def _cases(form_id: str) -> tuple[str, list[Case]]:
    """(reading, the form's cases): the printed reading's, or, for a form that only the
    papers' reading of Tables 1-2 generates, the papers'."""
    cases = catalog.cases_of(form_id)
    if cases:
        return "printed", cases
    return "paper", catalog.cases_of(form_id, paper=True)


@catalog.register_cache
@lru_cache(maxsize=64)
def candidates(form_id: str, max_cases: int = 2000) -> tuple[str, int, list[Case]]:
    """(reading, how many cases the form has, the simplest of them: at most about
    ``max_cases``, whole parameterisations); cached in memory and on disk (a general F has
    about 87 000 cases)."""

    def compute():
        reading, cases = _cases(form_id)
        n = len(cases)
        # the cases of the lowest parameter counts (all the cases of one semantics have the
        # same count, so groups stay whole)
        if n > max_cases:
            counts = np.array([parameter_count(c) for c in cases])
            cut = np.sort(counts)[max_cases]
            cases = [c for c, k in zip(cases, counts) if k < cut] or [
                c for c, k in zip(cases, counts) if k == cut
            ]
        return reading, n, cases

    return store.cached(f"candidates:{form_id}:{max_cases}", compute)


@catalog.register_cache
@lru_cache(maxsize=64)
def ordered(form_id: str, max_cases: int = 2000) -> list[Group]:
    """The candidate cases of the form grouped by parameterisation, simplest first: fewest
    parameters, then perspective before the affine approximations, exact rotations before
    expansions; cached in memory and on disk."""

    def compute():
        reading, _, cases = candidates(form_id, max_cases)
        kind = catalog.form(form_id).kind
        groups: dict[Semantics, list[Case]] = {}
        for c in cases:
            groups.setdefault(semantics(c, kind, reading), []).append(c)
        return sorted(
            groups.items(),
            key=lambda kv: (
                parameter_count(kv[1][0]),
                -kv[0].intrinsics.p,
                -kv[0].displacement.R,
                kv[1][0].values,
            ),
        )

    return store.cached(f"ordered:{form_id}:{max_cases}", compute)


@catalog.register_cache
@lru_cache(maxsize=64)
def reading_and_count(form_id: str, max_cases: int = 2000) -> tuple[str, int]:
    """The first two of :func:`candidates` (the reading, how many cases the form has) without
    reading its list of cases; cached in memory and on disk."""
    return tuple(
        store.cached(f"count:{form_id}:{max_cases}", lambda: candidates(form_id, max_cases)[:2])
    )


@catalog.register_cache
@lru_cache(maxsize=256)
def ordered_head(form_id: str, max_cases: int, n: int) -> list[Group]:
    """The first n groups of :func:`ordered`, stored apart: a search mostly ends within them,
    and the whole list of a general F (1726 groups) takes 15 ms to read."""
    key = f"ordered:{form_id}:{max_cases}:{n}"
    return store.cached(key, lambda: ordered(form_id, max_cases)[:n])


#: :func:`ordered_after` reads the groups in chunks of this many: a search past the simplest
#: mostly ends within the first, and the whole list of a general F (1726 groups) takes 5-15 ms
#: to read, and more where the reading triggers a full garbage collection.
CHUNK = 64


@catalog.register_cache
@lru_cache(maxsize=512)
def _ordered_chunk(form_id: str, max_cases: int, i: int) -> list[Group]:
    key = f"ordered:{form_id}:{max_cases}:chunk{CHUNK}:{i}"
    return store.cached(key, lambda: ordered(form_id, max_cases)[i * CHUNK : (i + 1) * CHUNK])


def ordered_after(form_id: str, max_cases: int, start: int):
    """The groups of :func:`ordered` from ``start`` on, read a chunk at a time as the caller
    goes (stored apart on disk)."""
    i, skip = divmod(start, CHUNK)
    while chunk := _ordered_chunk(form_id, max_cases, i):
        yield from chunk[skip:]
        skip, i = 0, i + 1


def common_key(case: Case) -> tuple[int, int] | None:
    """A common physical model: perspective, zero skew, unit aspect, known or constant
    principal point, known / constant / varying focal; no rotation, or one about a free axis or
    a coordinate axis; no translation, or a free one or one along a coordinate axis. A general
    form's simplest cases are quarter turns and partly constrained motions; these are what a
    user expects it to be explained by (and a similarity's, a zoom with a rotation about the
    optical axis). Returns (the axis component normalised to 1, 10 + the coordinate axis when
    the rotation is about one, or -1 without rotation; the same for the translation), or None
    for other cases."""
    from ..cases.families import axis_spec, translation_spec

    g = case.as_dict()
    if g.get("p") != 3 or g.get("g") != 1 or g.get("s") != 1 or g.get("c") not in (1, 2):
        return None
    if g.get("b", 1) != 1 or g.get("B", 1) != 1 or g["R"] not in (1, 4):
        return None
    axis = trans = -1
    if g["R"] == 4:
        k, sign, zeros = axis_spec(g["u"])
        if g.get("a") == 1 or sign != 1 or len(zeros) == 1:
            return None
        axis = k if not zeros else 10 + k
    if g["T"] == 2:
        k, zeros = translation_spec(g["t"])
        if len(zeros) == 1 or (g["R"] != 1 and g.get("Z") != 3):
            return None
        trans = k if not zeros else 10 + k
    return axis, trans


@catalog.register_cache
@lru_cache(maxsize=64)
def common_models(form_id: str) -> dict[tuple[int, int], list[Group]]:
    """The form's common camera models (:func:`common_key`) by normalised components, each a
    list of (semantics, cases), simplest first; cached in memory and on disk."""

    def compute():
        kind = catalog.form(form_id).kind
        reading, cases = _cases(form_id)
        groups: dict[tuple[int, int], dict[Semantics, list[Case]]] = {}
        for c in cases:
            key = common_key(c)
            if key is not None:
                groups.setdefault(key, {}).setdefault(semantics(c, kind, reading), []).append(c)
        return {
            key: sorted(g.items(), key=lambda kv: (parameter_count(kv[1][0]), kv[1][0].values))
            for key, g in groups.items()
        }

    return store.cached(f"common:{form_id}", compute)


def preferred_components(kind: str, M: np.ndarray) -> tuple[int, int]:
    """Which component of the rotation axis and of the translation to normalise to 1 (the
    largest, for conditioning), estimated from the form's matrix in internal coordinates
    (focal about 1, principal point about 0): the axis of H ~ K R K^-1 is its real
    eigenvector; the translation of F is the epipole of the second image, its axis that of the
    smaller rotation of F read as an essential matrix."""
    axis = 1
    trans = 2
    if kind == "H":
        w, V = np.linalg.eig(M)
        j = int(np.argmin(np.abs(w.imag)))
        if np.abs(w.imag).max() > 1e-9:  # a rotation: one real eigenvalue
            axis = int(np.argmax(np.abs(V[:, j].real)))
    else:
        U, _, Vt = np.linalg.svd(M)
        trans = int(np.argmax(np.abs(U[:, -1])))
        # the rotation of M read as an essential matrix (focal about 1): the smaller of the
        # two (the twisted pair) is the likelier; its axis's largest component
        W = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        Rs = [U @ Wk @ Vt for Wk in (W, W.T)]
        Rs = [R * np.sign(np.linalg.det(R)) for R in Rs]
        R = max(Rs, key=np.trace)
        w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        if np.linalg.norm(w) > 1e-9:
            axis = int(np.argmax(np.abs(w)))
    return axis, trans


def common_candidates(form: catalog.Form, M_hat: np.ndarray, limit: int) -> list[Group]:
    """The form's common camera models whose free axis and translation are normalised on the
    largest component of the form's estimate, simplest first (at most ``limit``)."""
    axis, trans = preferred_components(form.kind, M_hat)
    extra = [
        (sem, cs)
        for (ka, kt), models in common_models(form.id).items()
        if ka in (-1, axis) or ka >= 10
        if kt in (-1, trans) or kt >= 10
        for sem, cs in models
    ]
    extra.sort(key=lambda kv: (parameter_count(kv[1][0]), kv[1][0].values))
    return extra[:limit]
