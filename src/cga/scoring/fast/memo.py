"""An exact memo of evaluations, keyed by the program slots an evaluation read.

An evaluation depends on the program only through the slots it read before the
timer ran out (a gene's loop count, an instruction's code), and on its key only
through the ``Wait(Random)`` numbers it drew.  The kernel reports the slots in the
order it first read them (:data:`cga.scoring.fast.evaluator.OUT_FIELDS` ``slots_read``).
The order is itself a function of the values read: the first slot is always gene
0's loop count, and which slot comes next depends only on what was read so far.
So the evaluations that drew no random number form a decision tree (a trie):
each inner node names the next slot read, each edge is a value of that slot, each
leaf is a result.  A new program that walks to a leaf agrees with an earlier
program on every slot that program read, and so has its result bit for bit; one
that falls off the tree is simulated, and its path is added.

Evolved programs read 6 to 19 of their 49 slots, and most of a generation's
children differ from their parents only in slots that were never read, so most
evaluations are found here.  The memo holds at most ``capacity`` results; when it
is full it starts again empty (results do not depend on it, only speed does).
"""

from __future__ import annotations

import numpy as np

__all__ = ["EvaluationMemo"]


class EvaluationMemo:
    """Results of random-free evaluations in one arena with one robot.

    The tree is one dict keyed by the values read so far, in read order: the value
    of an inner node is the number of the next slot to read, that of a leaf the
    result.  (Node objects would be thousands of containers for Python's cycle
    collector to walk again and again; tuples of ints and arrays are not.)

    Args:
        capacity: most results held (each costs about 0.5 KB with its path).

    Attributes:
        lookups: programs looked up so far.
        hits: of those, found here.
    """

    def __init__(self, capacity: int = 200_000) -> None:
        if capacity < 1:
            raise ValueError("capacity must be at least 1")
        self.capacity = capacity
        self.lookups = 0
        self.hits = 0
        self._tree: dict[tuple[int, ...], int | np.ndarray] = {}
        self._size = 0

    @property
    def size(self) -> int:
        """Results held now."""
        return self._size

    def lookup(self, slots: list[int]) -> np.ndarray | None:
        """The stored result of a program (its 49 slot values, ``7 * gene + position``), or None."""
        self.lookups += 1
        tree = self._tree
        path: tuple[int, ...] = ()
        node = tree.get(path)
        while type(node) is int:
            path += (slots[node],)
            node = tree.get(path)
        if node is None:
            return None
        self.hits += 1
        return node  # type: ignore[return-value]

    def store(self, slots: list[int], reads: np.ndarray, result: np.ndarray) -> None:
        """Keep ``result`` of a program that drew no random number and read ``reads``
        (slot numbers in the order first read)."""
        if self._size >= self.capacity:
            self._tree = {}
            self._size = 0
        tree = self._tree
        path: tuple[int, ...] = ()
        for slot in reads.tolist():
            node = tree.setdefault(path, slot)
            if type(node) is not int:
                raise AssertionError("an evaluation read past a stored one's last slot")
            if node != slot:
                raise AssertionError(f"read order differs at slot {slot} (stored {node})")
            path += (slots[slot],)
        last = tree.get(path)
        if type(last) is int:
            raise AssertionError("an evaluation stopped where a stored one read on")
        if last is None:
            self._size += 1
        tree[path] = result.copy()
