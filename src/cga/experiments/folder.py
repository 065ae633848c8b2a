"""Results folders know what they are: a marker file, written first, names the kind.

Every folder a command writes (``cga reproduce``, ``cga evolve``, ``cga sweep`` and
the point folders of a sweep) starts with ``cga-folder.json``, written atomically
before anything else::

    {"format": "cga-folder", "version": 1, "kind": "evolve",
     "settings_sha256": "...", "layouts": {"maze.toml": {"sha256": "...", "text": "..."}},
     "tasks": {"t.toml": {"sha256": "...", "text": "..."}}}

* ``kind``: a name in :data:`KINDS`, the registry other commands extend with
  :func:`register_kind`; each kind names the file whose presence marks the folder
  finished (for all of today's kinds the front page, ``index.html``, written after
  the results: ``run.json`` of a run, ``summary.csv`` of an experiment).
* ``settings_sha256``: of the settings the folder was started with (the text of
  ``settings.toml``, or of the sweep file).
* ``layouts``: the content of every layout *file* the folder uses, by the name the
  settings give it; a resume uses this copy, not the file (which may have moved or
  changed).  Built-in layouts are copied too (an upgrade that changed one does not
  change a resumed run), all but the paper's three (``1``, ``2``, ``3``): §IV.D fixes
  them, a test pins their bytes, and the folder of ``cga reproduce`` keeps its bytes.
* ``tasks`` (only when the settings name tasks): each task, by the name the settings
  give it, as the TOML of the task loaded when the folder was started, its layout's
  content inside (:func:`cga.tasks.task_from_text`); a resume runs on this copy, and
  the same command given again with a task that now differs is refused.

:func:`claim` decides, before anything is written, whether a command may use a
folder: only a folder that does not exist yet (or is empty), or an unfinished
folder of the command's own kind started with the same settings and layouts.  A
finished folder is never changed by any command (there is no ``--force``: to run it
again, a user moves or removes it).  Everything else is
refused with an :class:`~cga.errors.InputError` (one line, exit status 2).

:meth:`Claim.take` then holds the folder: an exclusive ``flock`` of the folder itself
(no file is added to it), kept until the command returns (:func:`holding`) or its
process ends (``kill -9`` included: the kernel drops the lock with the process), and
checks again, under the lock, that the folder is as :func:`claim` found it.  So of two
commands started on one folder at once, one runs and the other is refused, changing
nothing: two identical ``cga compare --out X`` never both run every cell.  Worker
processes forked while a folder is held close their copy of its descriptor, so a
worker outliving a killed command never keeps the folder locked.  A sweep's point
folders are held by the sweep's lock.  On a file system without ``flock`` (some
network ones) folders are not locked.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import ParamSpec, TypeVar

from cga.errors import InputError
from cga.files import atomic_write_text, read_record, remove_stray_temporaries

try:
    import fcntl
except ImportError:  # pragma: no cover - no flock (Windows): folders are not locked
    fcntl = None  # type: ignore[assignment]

P = ParamSpec("P")
R = TypeVar("R")

__all__ = ["MARKER", "FolderKind", "KINDS", "register_kind", "REPRODUCE", "EVOLVE", "SWEEP", "SWEEP_POINT",
           "STUDY", "Marker", "read_marker", "sha256_text", "Claim", "claim", "release", "holding",
           "next_step", "expect_kind", "outside_results"]

MARKER = "cga-folder.json"
_VERSION = 1


@dataclass(frozen=True, slots=True)
class FolderKind:
    """A kind of results folder.

    Attributes:
        name: what the marker records (``"evolve"``).
        finished: the file whose presence marks a finished folder; it is written last.
        resume: how to continue an unfinished one, for messages (``{dir}`` is the folder).
            The same command given again, with the same ``--out``, continues it too.
        locked: :meth:`Claim.take` locks the folder; False for a folder inside another
            kind's, whose lock holds it (a sweep's points).
    """

    name: str
    finished: str
    resume: str
    locked: bool = True

    def resume_command(self, folder: Path) -> str:
        """The command that continues the unfinished ``folder`` of this kind."""
        return self.resume.format(dir=folder)


#: Every kind of folder, by name.  Register new ones with :func:`register_kind`.
KINDS: dict[str, FolderKind] = {}


def register_kind(kind: FolderKind) -> FolderKind:
    """Add ``kind`` to :data:`KINDS` (a name can be registered once)."""
    if kind.name in KINDS and KINDS[kind.name] != kind:
        raise ValueError(f"folder kind {kind.name!r} is registered already")
    KINDS[kind.name] = kind
    return kind


#: The file every kind writes last: the front page (:mod:`cga.view.frontpage`), made
#: from the results, so a folder whose results are written but whose page is not
#: (a kill in between) is unfinished, and a resume writes the page.
FRONT_PAGE = "index.html"
REPRODUCE = register_kind(FolderKind("reproduce", FRONT_PAGE, "cga reproduce --resume {dir}"))
EVOLVE = register_kind(FolderKind("evolve", FRONT_PAGE, "cga evolve --resume {dir}"))
SWEEP = register_kind(FolderKind("sweep", FRONT_PAGE, "cga sweep SWEEP.toml --out {dir} --resume"))
SWEEP_POINT = register_kind(FolderKind("sweep-point", FRONT_PAGE,
                                       "cga sweep SWEEP.toml --out <the sweep's folder> --resume", locked=False))
#: A study of ``cga compare`` (:mod:`cga.experiments.study`): finished once its front page is written, after its report.
STUDY = register_kind(FolderKind("study", FRONT_PAGE, "cga compare STUDY.toml --out {dir} --resume "
                                                      "(STUDY.toml: the study file, or {dir}/study.toml, its record)"))


def sha256_text(text: str) -> str:
    """SHA-256 of ``text`` in UTF-8, hex."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True, slots=True)
class Marker:
    """What ``cga-folder.json`` holds.

    Attributes:
        kind: the folder's kind (a key of :data:`KINDS`).
        settings_sha256: of the settings text the folder was started with.
        layouts: layout file name (as the settings give it) -> its TOML text.
        tasks: task name (as the settings give it) -> the task's recorded TOML text.
    """

    kind: str
    settings_sha256: str
    layouts: Mapping[str, str] = field(default_factory=dict)
    tasks: Mapping[str, str] = field(default_factory=dict)

    def to_json(self) -> str:
        """The marker file's text (the same bytes for the same marker; ``tasks`` only when there are some)."""
        def copies(texts: Mapping[str, str]) -> dict[str, dict[str, str]]:
            return {name: {"sha256": sha256_text(text), "text": text} for name, text in sorted(texts.items())}

        data = {"format": "cga-folder", "version": _VERSION, "kind": self.kind,
                "settings_sha256": self.settings_sha256, "layouts": copies(self.layouts)}
        if self.tasks:
            data["tasks"] = copies(self.tasks)
        return json.dumps(data, indent=1) + "\n"


def _enclosing(path: Path | str, itself: bool = True) -> Path | None:
    """The nearest folder holding a marker at ``path`` (unless ``itself`` is False) or above it; None: none."""
    here = Path(path).resolve()
    for folder in (here, *here.parents) if itself else here.parents:
        if (folder / MARKER).is_file():
            return folder
    return None


def outside_results(path: Path | str, itself: bool = True) -> None:
    """Refuse a path the user named for a file or folder a command writes (``-o``, ``--plot``,
    ``--trajectory``, ``--programs``, a new ``--out``'s parent) where it lies in a cga results
    folder: ``path`` itself (unless ``itself`` is False: a results folder's own ``--out``, which
    :func:`claim` decides on) or a folder above it holds a marker.  Only a folder's own command
    writes in it, so no command, however misused, changes a finished run.

    Raises:
        InputError: naming the path and the results folder it is in.
    """
    folder = _enclosing(path, itself)
    if folder is not None:
        raise InputError(str(path), "", f"is inside the cga results folder {folder}, which only the command "
                                        "that made it writes; choose a path outside it")


def refuse_unfinished(path: Path | str, what: str) -> None:
    """Refuse to write ``what`` (derived pages: :func:`cga.experiments.replays.view_folder`) at
    ``path`` where it lies in an unfinished results folder (``path`` itself or a folder above it
    holds a marker and not its kind's finished file): only the folder's own command writes in
    it, and a front page written there would mark it finished before it is.

    Raises:
        InputError: naming the path, the folder and how to continue it.
    """
    folder = _enclosing(path)
    if folder is None:
        return
    kind = KINDS[read_marker(folder).kind]  # type: ignore[union-attr]
    if not (folder / kind.finished).exists():
        raise InputError(str(path), "", f"lies in the unfinished cga results folder {folder}, which only "
                                        f"its own command writes: its {what} are written when it finishes; "
                                        f"{next_step(folder, kind)}")


def read_marker(folder: Path) -> Marker | None:
    """The marker of ``folder``; None when it has none.

    Raises:
        InputError: for a marker that is not one (naming the file and the key).
    """
    path = Path(folder) / MARKER
    if not path.is_file():
        return None
    where = str(path)
    data = read_record(path, "cga-folder", _VERSION, "folder marker")
    kind, digest = data.get("kind"), data.get("settings_sha256")
    if kind not in KINDS:
        raise InputError(where, "key 'kind'", f"unknown folder kind {kind!r} (known: {', '.join(KINDS)})")
    if not isinstance(digest, str):
        raise InputError(where, "key 'settings_sha256'", "expected a string")

    def copies(key: str, what: str) -> dict[str, str]:
        entries = data.get(key, {})
        if not isinstance(entries, dict):
            raise InputError(where, f"key {key!r}", "expected a table")
        texts: dict[str, str] = {}
        for name, entry in entries.items():
            text = entry.get("text") if isinstance(entry, dict) else None
            if not isinstance(text, str) or entry.get("sha256") != sha256_text(text):
                raise InputError(where, f"key '{key}.{name}'", f"the recorded {what} does not match its sha256 "
                                                               "(tampered or damaged)")
            texts[name] = text
        return texts

    return Marker(kind, digest, copies("layouts", "layout"), copies("tasks", "task"))


def _empty(folder: Path) -> bool:
    """Nothing in ``folder`` but what a kill inside the marker's write leaves."""
    return all(p.is_file() and p.name.startswith(".") and p.name.endswith(".tmp") for p in folder.iterdir())


def next_step(folder: Path, kind: FolderKind) -> str:
    """What to do with ``folder``, a ``kind`` folder, for a message: how to continue it
    while it is unfinished, or that it is finished (never a ``--resume`` of a finished
    folder)."""
    if (Path(folder) / kind.finished).exists():
        return f"it is finished ({kind.finished} is written), and no command changes it"
    return f"continue it with: {kind.resume_command(folder)}"


def expect_kind(folder: Path, kind: FolderKind) -> Marker:
    """For ``--resume DIR``: the marker of ``folder``, which must be an unfinished ``kind``.

    Raises:
        InputError: the folder does not exist, is not a cga folder, is another kind,
            or is finished.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(str(folder), "", "does not exist; nothing to resume")
    marker = read_marker(folder)
    if marker is None:
        raise InputError(str(folder), "", f"holds no {MARKER}: not a results folder of this cga "
                                          "(or made by an older one); nothing to resume")
    if marker.kind != kind.name:
        raise InputError(str(folder), "", f"holds results of kind {marker.kind!r}, not {kind.name!r}; "
                                          f"{next_step(folder, KINDS[marker.kind])}")
    if (folder / kind.finished).exists():
        raise InputError(str(folder), "", f"is finished ({kind.finished} is written; kind {kind.name!r}): "
                                          "there is nothing to resume, and results are never overwritten")
    return marker


#: The folders this process holds: the folder's key (:func:`_key`) -> its open descriptor.
_HELD: dict[Path, int] = {}


def _key(folder: Path) -> Path:
    """A held folder's key: its absolute path, the same after the folder is renamed away."""
    folder = Path(folder)
    return folder.parent.resolve() / folder.name


def _forget_locks() -> None:
    """In a forked child (a worker process): close the inherited descriptors, so that
    only the process that claimed a folder holds it (a lock lives while any descriptor
    of its open file does; closing the child's copy leaves the parent's lock)."""
    for fd in _HELD.values():
        os.close(fd)
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_locks)


def _lock(folder: Path) -> None:
    """Hold ``folder`` (a directory) for this process, or refuse: another process holds it."""
    key = _key(folder)
    if fcntl is None or key in _HELD:
        return
    fd = os.open(folder, os.O_RDONLY)  # not inherited by programs this process runs (O_CLOEXEC)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise InputError(str(folder), "", "is in use by another cga command (which holds its lock); wait for "
                                          "it to end, or choose another --out") from None
    except OSError:  # a file system without flock: unlocked, as before locks
        os.close(fd)
        return
    _HELD[key] = fd


def release(folder: Path) -> None:
    """Let go of ``folder``, held since :meth:`Claim.take` (nothing if it is not held)."""
    fd = _HELD.pop(_key(folder), None)
    if fd is not None:
        os.close(fd)


def holding(command: Callable[P, R]) -> Callable[P, R]:
    """Decorator of a command that claims folders: the folders a call takes
    (:meth:`Claim.take`) are released when it returns or raises."""
    @functools.wraps(command)
    def held(*args: P.args, **kwargs: P.kwargs) -> R:
        before = set(_HELD)
        try:
            return command(*args, **kwargs)
        finally:
            for key in set(_HELD) - before:
                os.close(_HELD.pop(key))
    return held


@dataclass(frozen=True, slots=True)
class Claim:
    """A command's right to use a folder, decided before anything is written.

    Attributes:
        folder: the results folder.
        marker: the marker it has or will have.
        fresh: nothing of it exists yet; :meth:`take` writes the marker.
        finished: the folder was finished when it was claimed (a sweep's point
            whose summary is written again).
    """

    folder: Path
    marker: Marker
    fresh: bool
    finished: bool = False

    def take(self) -> None:
        """Hold the folder (until the end of a :func:`holding` call, :func:`release`,
        or the process), check that it is still as claimed, then write the marker
        first (atomically); in a folder that goes on, remove what a kill inside a write left.

        Raises:
            InputError: another command holds the folder, or changed it since
                :func:`claim` looked (it began, went on or finished meanwhile).
        """
        self.folder.mkdir(parents=True, exist_ok=True)
        self._hold(fresh=self.fresh, finished=self.finished)
        remove_stray_temporaries(self.folder)
        if self.fresh:
            atomic_write_text(self.folder / MARKER, self.marker.to_json())

    def _hold(self, fresh: bool, finished: bool) -> None:
        """Lock the folder (if its kind is locked), then refuse, letting go of it, if it
        is no longer as claimed: begun, where it was fresh; another marker, or finished
        or unfinished, where it went on."""
        if KINDS[self.marker.kind].locked:
            _lock(self.folder)
        now = read_marker(self.folder)
        if fresh:
            changed = now is not None or not _empty(self.folder)
        else:
            done = now is not None and (self.folder / KINDS[now.kind].finished).exists()
            same = now is not None and (now.kind == self.marker.kind if finished else now == self.marker)
            changed = not same or done != finished
        if changed:
            release(self.folder)
            raise InputError(str(self.folder), "", "was changed by another cga command while this one checked "
                                                   "it; look at it again (cga show DIR), or choose another --out")


def claim(folder: Path, kind: FolderKind, settings: str, layouts: Mapping[str, str | None] | None = None, *,
          resume: bool = False, look: bool = True, finished_ok: bool = False,
          tasks: Mapping[str, str | None] | None = None) -> Claim:
    """May ``kind``'s command, with these settings and layouts, use ``folder``?

    Writes nothing: the caller calls :meth:`Claim.take` once every check of the
    command has passed.

    Args:
        folder: the results folder.
        kind: the command's kind of folder.
        settings: the settings text it runs with (hashed into the marker).
        layouts: each layout file the settings name -> its text as read now, or
            None where the file cannot be read (a resume from another folder): then
            the recorded copy is used.  The paper's layouts 1, 2, 3 are left out.
        resume: ``--resume`` was given: the folder must be an unfinished ``kind``,
            and layouts come from the recorded copies, whatever the files hold now.
        look: False when the folder is known to be fresh (inside a new sweep).
        finished_ok: a finished folder of ``kind`` with the same settings is continued
            (the points of a resumed sweep: their summaries are written again, with
            the same bytes).
        tasks: each task the settings name -> its recorded TOML as loaded now
            (:func:`cga.tasks.load_task`), or None on a resume: as ``layouts``.

    Returns:
        the claim; its ``marker.layouts`` and ``marker.tasks`` hold the layouts and tasks to run with.

    Raises:
        InputError: naming the folder (or the layout), with what is wrong.
    """
    folder = Path(folder)
    layouts, tasks = dict(layouts or {}), dict(tasks or {})
    where = str(folder)

    def started_now() -> Marker:
        missing = [name for name, text in layouts.items() if text is None]
        if missing:
            raise InputError(missing[0], "", "no such layout file (built-in layouts: 1, 2, 3)")
        missing = [name for name, text in tasks.items() if text is None]
        if missing:
            raise InputError(missing[0], "", "no such task file")
        return Marker(kind.name, sha256_text(settings), {k: v for k, v in layouts.items() if v is not None},
                      {k: v for k, v in tasks.items() if v is not None})

    if resume:
        marker = expect_kind(folder, kind)
    else:
        found = read_marker(folder) if look and folder.exists() else None
        if found is None:
            if look and folder.exists() and (not folder.is_dir() or not _empty(folder)):
                what = "a file, not a folder" if not folder.is_dir() else f"not a cga results folder (no {MARKER})"
                raise InputError(where, "", f"exists and is {what}; choose another --out")
            return Claim(folder, started_now(), fresh=True)
        marker = found
        if marker.kind != kind.name:
            raise InputError(where, "", f"holds results of kind {marker.kind!r}, which are never mixed with "
                                        f"{kind.name!r} ones; choose another --out "
                                        f"({next_step(folder, KINDS[marker.kind])})")
        if (folder / kind.finished).exists() and not finished_ok:
            raise InputError(where, "", f"holds finished results (kind {kind.name!r}); choose another --out "
                                        "(results are never overwritten: to run it again, move or remove it yourself)")
    if marker.settings_sha256 != sha256_text(settings):
        raise InputError(where, "", f"holds unfinished results (kind {kind.name!r}) started with other settings; "
                                    "choose another --out (or continue it with its own settings: "
                                    f"{kind.resume_command(folder)})")
    for key, given, kept in (("layout", layouts, marker.layouts), ("task", tasks, marker.tasks)):
        for name, text in given.items():
            recorded = kept.get(name)
            if recorded is None:
                raise InputError(str(folder / MARKER), f"key '{key}s.{name}'", f"the {key} is not recorded; "
                                                                               "this folder cannot be resumed")
            if not resume and text is not None and text != recorded:
                raise InputError(name, "", f"differs from the {key} {where} was started with "
                                           f"(recorded in {MARKER}); restore it or choose another --out")
    return Claim(folder, marker, fresh=False, finished=(folder / kind.finished).exists())
