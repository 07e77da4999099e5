"""Exceptions of the public API, in one hierarchy: each says what is wrong and what to do.

Every error about the user's input (the API's arguments, the files the readers are given, a
catalog label or form id, a size over a documented limit) is a :class:`MotionformsError`, a
``ValueError``; the catalog's lookups are also ``KeyError`` / ``LookupError`` as a mapping's
are. The command line turns each into one line on stderr and exit code 2 (see ``--help``)::

    MotionformsError (ValueError)
    ├── InvalidInputError          shapes, non-finite values, sizes, focal, principal point
    │   ├── TooFewMatchesError
    │   └── LimitExceededError     matches, pixels: over a limit of LimitOptions
    ├── MatchesFileError           a matches file that cannot be read
    ├── ImageError                 an image that cannot be read or matched
    ├── VideoError                 a video that cannot be opened, or the video's arguments
    │   └── TooFewFramesError
    ├── LabelError                 a case label that cannot be read
    ├── UnknownFormError (KeyError)
    ├── CaseNotInCatalogError (LookupError)
    ├── CatalogFileError           a catalog file that is not one, or cannot be written
    └── NoModelError               nothing fitted: analyze() reports it as degenerate

    CatalogMissingError (FileNotFoundError)   no catalog file where one is read: exit code 1
"""

__all__ = [
    "MotionformsError",
    "InvalidInputError",
    "TooFewMatchesError",
    "LimitExceededError",
    "MatchesFileError",
    "ImageError",
    "VideoError",
    "TooFewFramesError",
    "LabelError",
    "UnknownFormError",
    "CaseNotInCatalogError",
    "CatalogFileError",
    "CatalogMissingError",
    "NoModelError",
]


class MotionformsError(ValueError):
    """Base class of motionforms' errors about the user's input."""


class InvalidInputError(MotionformsError):
    """Wrong shapes, non-finite values, bad image size, focal or principal point."""


class TooFewMatchesError(InvalidInputError):
    """Fewer matches than any form can be estimated from."""


class LimitExceededError(InvalidInputError):
    """An input over a documented size limit (:class:`~motionforms.options.LimitOptions`):
    the message names the limit and the option that raises it."""


class MatchesFileError(MotionformsError):
    """A matches file that is missing, empty, ragged or not numeric."""


class ImageError(MotionformsError):
    """An image that cannot be read, or images that cannot be matched."""


class VideoError(MotionformsError):
    """A video that cannot be opened or decoded, or arguments of the video analysis."""


class TooFewFramesError(VideoError):
    """A video of which fewer than the two frames a pair needs can be read (or are kept)."""


class LabelError(MotionformsError):
    """A case label that cannot be read; the message names the offending part."""


class UnknownFormError(MotionformsError, KeyError):
    """No form with that id in the catalog."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the message readable
        return str(self.args[0]) if self.args else ""


class CaseNotInCatalogError(MotionformsError, LookupError):
    """A well-formed label that is not one of the enumerated cases."""


class CatalogFileError(MotionformsError):
    """A file given as the catalog (:func:`motionforms.catalog.use`) that is not one."""


class CatalogMissingError(FileNotFoundError):
    """No catalog file at the path :func:`motionforms.catalog.use` names (an ``OSError``, as a
    missing file is: the command line's exit code 1)."""


class NoModelError(MotionformsError):
    """No form could be fitted to the matches (every sample degenerate, or no hypothesis):
    :func:`motionforms.analyze` reports it as a degenerate analysis, with its reason."""
