"""Checkpoints of a run: resume after ``kill -9`` and end byte-identical.

What a run's state is: the current population with its scores and evaluation
keys, the generation number, and the history (the log so far).  The random
streams need no saving: generation ``g`` draws from the generator of spawn key
``(..., g)``, which depends on nothing else (:func:`cga.methods.ga.generation_rng`).

Files, in the run's folder, both written atomically (temporary file, fsync,
``os.replace``, fsync of the folder):

* ``checkpoint-GGGGGG.npz``: the arrays (NumPy's format; loaded with
  ``allow_pickle=False``, so no object is ever unpickled);
* ``checkpoint.json``: the manifest, written second: format, version,
  generation, the SHA-256 of the ``.npz``, and the run's settings (text and
  SHA-256).  It is the
  commit point: until it is replaced, the previous checkpoint stands.  Older
  ``.npz`` files are removed after it.

The run is a :class:`cga.methods.ga.CyclicGA` or any method of :mod:`cga.methods`
(:class:`Resumable`: its ``state()`` is arrays and ints; the ints, the generation
and the evaluations, go into the manifest and the arrays into the ``.npz``).  The
paper's GA behind the method interface writes the very file the GA writes.

A checkpoint of another format version, for other settings, or whose ``.npz`` does
not match the manifest's checksum (tampered, or damaged) is refused with a clear
message.
"""

from __future__ import annotations

import hashlib
import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Protocol

import numpy as np

from cga.errors import InputError
from cga.files import atomic_write_bytes, atomic_write_text, read_record
from cga.methods.ga import CyclicGA, GenerationRecord, Scores

__all__ = ["CHECKPOINT_VERSION", "MANIFEST", "save_checkpoint", "load_checkpoint", "Checkpointer", "history_arrays",
           "history_records", "scores_arrays", "scores_from_arrays", "ga_arrays", "restore_ga", "Resumable", "State"]

CHECKPOINT_VERSION = 1
MANIFEST = "checkpoint.json"
_HISTORY = ("generation", "best", "mean", "worst", "best_index", "best_program", "best_min_distance",
            "best_time_to_light", "best_key", "evaluations")


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def history_arrays(history: Sequence[GenerationRecord]) -> dict[str, np.ndarray]:
    """A log as arrays, one per record field (``history_<field>``), for an ``.npz``."""
    return {f"history_{name}": np.asarray([getattr(r, name) for r in history],
                                          dtype=np.uint64 if name == "best_key" else None)
            for name in _HISTORY}


def history_records(arrays: Mapping[str, np.ndarray]) -> list[GenerationRecord]:
    """The log that :func:`history_arrays` wrote, record for record."""
    hist = {n: arrays[f"history_{n}"] for n in _HISTORY}
    return [
        GenerationRecord(
            generation=int(hist["generation"][i]), best=float(hist["best"][i]), mean=float(hist["mean"][i]),
            worst=float(hist["worst"][i]), best_index=int(hist["best_index"][i]),
            best_program=hist["best_program"][i].copy(), best_min_distance=float(hist["best_min_distance"][i]),
            best_time_to_light=float(hist["best_time_to_light"][i]), best_key=int(hist["best_key"][i]),
            evaluations=int(hist["evaluations"][i]),
        )
        for i in range(len(hist["generation"]))
    ]


def scores_arrays(scores: Scores, prefix: str = "score_") -> dict[str, np.ndarray]:
    """Scores as arrays named ``<prefix><field>``."""
    return {f"{prefix}{name}": np.asarray(v) for name, v in zip(Scores._fields, scores)}


def scores_from_arrays(arrays: Mapping[str, np.ndarray], prefix: str = "score_") -> Scores:
    """The scores that :func:`scores_arrays` wrote."""
    return Scores(*(arrays[f"{prefix}{n}"] for n in Scores._fields))


def ga_arrays(ga: CyclicGA) -> dict[str, np.ndarray]:
    """The arrays of a GA's state after a generation: population, keys, scores, log."""
    assert ga.scores is not None
    return {"population": ga.population, "keys": ga.keys, **scores_arrays(ga.scores), **history_arrays(ga.history)}


def restore_ga(ga: CyclicGA, arrays: Mapping[str, np.ndarray], generation: int, evaluations: int) -> None:
    """Put ``ga`` in the state that :func:`ga_arrays` saved after ``generation``."""
    ga.population = arrays["population"]
    ga.keys = arrays["keys"]
    ga.scores = scores_from_arrays(arrays)
    ga.history = history_records(arrays)
    ga.generation = generation
    ga.evaluations = evaluations


#: A run's state: arrays (programs, keys, scores, the log) and ints (the generation, the evaluations).
State = Mapping[str, "np.ndarray | int"]


class Resumable(Protocol):
    """What a checkpoint needs of a method (:class:`cga.methods.Method`).

    Attributes:
        seed: the run's seed sequence; all the method's randomness comes from it.
        generation: the last step asked for (-1 before the first).
        evaluations: evaluations told so far.
    """

    seed: np.random.SeedSequence

    @property
    def generation(self) -> int: ...

    @property
    def evaluations(self) -> int: ...

    @property
    def done(self) -> bool:
        """True once the budget is spent or a stop was requested."""
        ...

    def state(self) -> dict[str, np.ndarray | int]:
        """Everything a resumed run needs, as arrays and ints (after a tell): ``generation``
        and ``evaluations`` as ints, the rest arrays."""
        ...

    def restore(self, state: State) -> None:
        """Go back to a :meth:`state` of a method with the same settings and seed."""
        ...


def _arrays(ga: CyclicGA | Resumable) -> dict[str, np.ndarray]:
    if isinstance(ga, CyclicGA):
        return ga_arrays(ga)
    state = ga.state()
    assert (state["generation"], state["evaluations"]) == (ga.generation, ga.evaluations)
    return {k: np.asarray(v) for k, v in state.items() if k not in ("generation", "evaluations")}


def save_checkpoint(folder: Path, ga: CyclicGA | Resumable, settings: str) -> None:
    """Write the state of ``ga`` (the GA or a method) after its current generation."""
    buf = io.BytesIO()
    np.savez(buf, **_arrays(ga))  # type: ignore[arg-type]  # (numpy's stub takes a key for allow_pickle)
    data = buf.getvalue()
    name = f"checkpoint-{ga.generation:06d}.npz"
    atomic_write_bytes(folder / name, data)
    manifest = {
        "format": "cga-checkpoint", "version": CHECKPOINT_VERSION, "generation": ga.generation,
        "evaluations": ga.evaluations, "arrays": name, "arrays_sha256": _sha256(data),
        "settings_sha256": _sha256(settings.encode()), "spawn_key": list(ga.seed.spawn_key),
        "settings": settings,
    }
    atomic_write_text(folder / MANIFEST, json.dumps(manifest, indent=1) + "\n")
    for old in folder.glob("checkpoint-*.npz"):
        if old.name != name:
            old.unlink(missing_ok=True)


def load_checkpoint(folder: Path, ga: CyclicGA | Resumable, settings: str) -> bool:
    """Restore ``ga`` (the GA or a method) from the checkpoint in ``folder``; False if there is none.

    Raises:
        InputError: for a checkpoint of another version or other settings, or one
            whose arrays do not match the manifest's checksum or lack one of the run's.
    """
    path = folder / MANIFEST
    if not path.exists():
        return False
    where = str(path)
    manifest = read_record(path, "cga-checkpoint", CHECKPOINT_VERSION, "checkpoint")
    if manifest.get("settings_sha256") != _sha256(settings.encode()):
        raise InputError(where, "key 'settings_sha256'", "the checkpoint was made with other settings")
    name = manifest.get("arrays")
    if not isinstance(name, str) or "/" in name or not name.startswith("checkpoint-"):
        raise InputError(where, "key 'arrays'", "bad file name")
    try:
        data = (folder / name).read_bytes()
    except OSError as exc:
        raise InputError(str(folder / name), "", exc.strerror or "cannot be read") from None
    if _sha256(data) != manifest.get("arrays_sha256"):
        raise InputError(str(folder / name), "", "does not match the checksum in checkpoint.json "
                                                 "(tampered or damaged); refusing to resume")
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    generation, evaluations = int(manifest["generation"]), int(manifest["evaluations"])
    try:
        if isinstance(ga, CyclicGA):
            restore_ga(ga, arrays, generation, evaluations)
        else:
            ga.restore({**arrays, "generation": generation, "evaluations": evaluations})
    except KeyError as exc:
        raise InputError(str(folder / name), f"array {exc.args[0]!r}", "missing: not a checkpoint of this "
                                                                       "run's method") from None
    return True


class Checkpointer:
    """Observer of the GA or a method: a checkpoint every ``every`` generations (not after the last)."""

    def __init__(self, folder: Path, settings: str, every: int) -> None:
        self.folder = folder
        self.settings = settings
        self.every = every

    def on_generation(self, ga: CyclicGA | Resumable, record: GenerationRecord) -> None:
        if self.every > 0 and record.generation % self.every == 0 and not ga.done:
            self.folder.mkdir(parents=True, exist_ok=True)
            save_checkpoint(self.folder, ga, self.settings)
