"""Errors that name the file and the place in it, so the CLI can print one line.

Every parser in the project (programs, layouts, configs, robot models) raises
:class:`InputError`; the command line turns it into ``cga: FILE:LINE: message``
and exit status 2, with no traceback.  A value that a file or flag held, but that
the code a translation writes cannot take (NQC's ``Wait`` takes 0..32767 ticks),
is a :class:`LimitError` naming the key; the command line adds the file.
"""

from __future__ import annotations

__all__ = ["InputError", "LimitError", "last_line"]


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


class LimitError(ValueError):
    """A value outside what a target (NQC, NXC, Pybricks) can take.

    Args:
        key: the key or flag that gave the value (``spin_deg_per_tick``, ``--spin-wait``).
        message: what the value gives and the target's limit.
    """

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}")


def last_line(text: str) -> int:
    """The number of a text's last line (1 for an empty text): where "the file ends" is."""
    return max(1, text.count("\n") + (0 if text.endswith("\n") else 1))
