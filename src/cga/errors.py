"""Errors that name the file and the place in it, so the CLI can print one line.

Every parser in the project (programs, layouts, configs, robot models) raises
:class:`InputError`; the command line turns it into ``cga: FILE:LINE: message``
and exit status 2, with no traceback.
"""

from __future__ import annotations

__all__ = ["InputError"]


class InputError(ValueError):
    """A file a user passed in is wrong.

    Args:
        path: the file, as the user named it.
        where: ``"line 3"``, ``"key 'ga.population'"`` or ``""`` when the whole
            file is at fault.
        message: what is wrong, in a few words.
    """

    def __init__(self, path: str, where: str, message: str) -> None:
        self.path = str(path)
        self.where = where
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        place = f"{self.path}: {self.where}" if self.where else self.path
        return f"{place}: {self.message}"
