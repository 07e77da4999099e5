"""Camera-motion primitives: CameraBench's camera-centric names from signed rates.

Conventions (OpenCV's camera frame, x right, y down, z forward; see :mod:`.motion`):

==============  ==============================================  =========================
rate            positive means                                  negative means
==============  ==============================================  =========================
``pan_deg``     the camera turns right (content moves left)     pan-left
``tilt_deg``    it turns up (content moves down)                tilt-down
``roll_deg``    it turns clockwise seen from behind it          roll-ccw
``zoom``        (focal ratio per frame) > 1: the focal grows    < 1: zoom-out
direction x     it moves right                                  truck-left
direction y     it moves down                                   pedestal-up (y is down)
direction z     it moves forward                                dolly-out
==============  ==============================================  =========================

A component is named only when its rate is at least ``z`` of its standard errors from zero
(:attr:`VideoOptions.significance`) *and* it moves the image, over the phase, by at least ``z``
times the noise of one tracked point: the mean of hundreds of tracks is precise far below the
systematic errors of a codec or an interpolation (whose size is that of a point's noise), so a
motion smaller than one point's noise is not called a move however many tracks average it. Both
thresholds come from the noise of the data and the number of pairs that measured it, not from a
fixed number of degrees. A phase where nothing is named is ``static``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PRIMITIVES", "name_primitives"]

PRIMITIVES = ("static", "pan-left", "pan-right", "tilt-up", "tilt-down", "roll-cw", "roll-ccw",
              "zoom-in", "zoom-out", "dolly-in", "dolly-out", "truck-left", "truck-right",
              "pedestal-up", "pedestal-down")  # fmt: skip

_ROTATIONS = (("pan_deg", "pan-right", "pan-left"), ("tilt_deg", "tilt-up", "tilt-down"),
              ("roll_deg", "roll-cw", "roll-ccw"))  # fmt: skip
_TRANSLATIONS = (("truck-right", "truck-left"), ("pedestal-down", "pedestal-up"),
                 ("dolly-in", "dolly-out"))  # fmt: skip


def _z(value: float, std: float) -> float:
    if not np.isfinite(value):
        return 0.0
    return abs(value) / std if std > 0 else (np.inf if value else 0.0)


def name_primitives(rates: dict, z: float, floors: dict | None = None) -> list[str]:
    """The primitives that ``rates`` (``{"pan_deg": {"value", "std"}, ...}``) show at ``z``
    standard errors and above ``floors`` (the smallest visible rate of each key, for ``zoom``
    of its distance from 1, for ``translation`` of each component of the direction, a
    3-sequence); ``["static"]`` when none does."""
    floors = floors or {}
    out = []
    for key, pos, neg in _ROTATIONS:
        r = rates.get(key)
        if r is None or abs(r["value"]) < floors.get(key, 0):
            continue
        if _z(r["value"], r["std"]) >= z:
            out.append(pos if r["value"] > 0 else neg)
    r = rates.get("zoom")
    if (r is not None and _z(r["value"] - 1.0, r["std"]) >= z
            and abs(r["value"] - 1) >= floors.get("zoom", 0)):  # fmt: skip
        out.append("zoom-in" if r["value"] > 1 else "zoom-out")
    r = rates.get("translation_direction")
    if r is not None:
        lim = floors.get("translation", (0.0, 0.0, 0.0))
        for (pos, neg), v, s, m in zip(_TRANSLATIONS, r["value"], r["std"], lim):
            if _z(v, s) >= z and abs(v) >= m:
                out.append(pos if v > 0 else neg)
    return out or ["static"]
