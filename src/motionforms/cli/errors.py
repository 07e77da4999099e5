"""The command line's errors, its parser and its exit codes."""

from __future__ import annotations

import argparse


class CLIError(Exception):
    """An error reported as one line on stderr; ``type_name`` is the error's type in the JSON
    report (the library's exception a command turned into a CLIError, by default CLIError)."""

    def __init__(self, message: str, type_name: str | None = None):
        super().__init__(message)
        self.type_name = type_name or type(self).__name__


class UsageError(CLIError):
    """Arguments that the command line parser rejects."""


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors raised (for main to report them, in JSON too) not exited."""

    def error(self, message: str):
        exc = UsageError(message)
        exc.prog, exc.usage = self.prog, self.format_usage()
        raise exc


_EXIT_CODES = (
    "exit codes: 0 success; 1 `catalog build --check` found differences, or the catalog file "
    "is missing; 2 bad input or arguments (an input over a limit included); 3 an internal "
    "error (a bug). Errors are one line on stderr (a usage error after the usage); with "
    '--json, also {"error": {"type": ..., "message": ...}} on stdout. The messages of '
    "OpenCV, libpng, libjpeg and FFmpeg are captured (shown with --verbose)."
)
