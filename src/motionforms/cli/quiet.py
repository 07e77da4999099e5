"""The libraries' own messages kept off the command's stderr.

libpng, libjpeg, FFmpeg and OpenCV's log write to file descriptor 2 from C, whatever Python's
``sys.stderr`` is; a truncated PNG printed ``libpng error: Read Error`` beside the command's
one error line. While a command runs, descriptor 2 goes to a temporary file (and Python's
warnings with it); ``sys.stderr`` keeps writing where it did. ``--verbose`` shows what was
captured, after the command.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
import warnings

__all__ = ["captured_stderr"]


def _writes_to_fd2(stream) -> bool:
    try:
        return stream.fileno() == 2
    except (AttributeError, OSError, ValueError):  # pytest's capture, a StringIO
        return False


@contextlib.contextmanager
def captured_stderr(show: bool = False):
    """Descriptor 2 and Python's warnings captured for the block; ``show``: written to stderr
    after it."""
    os.environ.setdefault("OPENCV_LOG_LEVEL", "ERROR")
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # AV_LOG_QUIET
    try:
        saved = os.dup(2)
    except OSError:  # no descriptor 2 at all (a daemon)
        yield
        return
    tmp = tempfile.TemporaryFile()
    old_stderr, old_show = sys.stderr, warnings.showwarning
    with contextlib.suppress(Exception):
        old_stderr.flush()
    os.dup2(tmp.fileno(), 2)
    if _writes_to_fd2(old_stderr):
        raw = os.fdopen(os.dup(saved), "wb", buffering=0)
        sys.stderr = io.TextIOWrapper(raw, encoding=getattr(old_stderr, "encoding", None),
                                      errors="backslashreplace", line_buffering=True)  # fmt: skip

    def showwarning(message, category, filename, lineno, file=None, line=None):
        tmp.write(warnings.formatwarning(message, category, filename, lineno, line).encode())

    warnings.showwarning = showwarning
    try:
        yield
    finally:
        warnings.showwarning = old_show
        if sys.stderr is not old_stderr:
            with contextlib.suppress(Exception):
                sys.stderr.close()
            sys.stderr = old_stderr
        os.dup2(saved, 2)
        os.close(saved)
        if show:
            tmp.seek(0)
            text = tmp.read().decode(errors="backslashreplace")
            if text:
                sys.stderr.write(text if text.endswith("\n") else text + "\n")
        tmp.close()
