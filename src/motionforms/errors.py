"""Exceptions of the public API: each says what is wrong and what to do."""

__all__ = [
    "MotionformsError",
    "InvalidInputError",
    "TooFewMatchesError",
    "MatchesFileError",
    "VideoError",
    "TooFewFramesError",
    "NoModelError",
]


class MotionformsError(ValueError):
    """Base class of motionforms' errors about the user's input."""


class InvalidInputError(MotionformsError):
    """Wrong shapes, non-finite values, bad image size, focal or principal point."""


class TooFewMatchesError(InvalidInputError):
    """Fewer matches than any form can be estimated from."""


class MatchesFileError(MotionformsError):
    """A matches file that is missing, empty, ragged or not numeric."""


class VideoError(MotionformsError):
    """A video that cannot be opened or decoded, or arguments of the video analysis."""


class TooFewFramesError(VideoError):
    """A video of which fewer than the two frames a pair needs can be read (or are kept)."""


class NoModelError(MotionformsError):
    """No form could be fitted to the matches (every sample degenerate, or no hypothesis):
    :func:`motionforms.analyze` reports it as a degenerate analysis, with its reason."""
