"""The project's one exception type: every bad input names its file, line and field."""

from __future__ import annotations


class VizSimError(Exception):
    """A user-facing error. ``str()`` gives ``FILE:LINE: field: what was expected``.

    The CLI prints that one line and exits with code 2.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        field: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = None if file is None else str(file)
        self.line = line
        self.field = field

    def __str__(self) -> str:
        where = ""
        if self.file is not None:
            where = self.file + (f":{self.line}" if self.line is not None else "") + ": "
        what = f"{self.field}: " if self.field else ""
        return f"{where}{what}{self.message}"


class BadaFileError(VizSimError):
    """A BADA 3 file that is truncated, corrupt or missing a field."""


class UnknownAircraftError(VizSimError):
    """An aircraft code that neither the models nor the synonym file know."""
