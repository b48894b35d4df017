"""Undo and redo of maze edits: each gesture (a click, a stroke, a rectangle, Clear all) is
one :class:`Change`, the bounding box of the cells it changed with their values before and
after, so a 500 x 500 maze keeps a long history in little memory."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MAX_CHANGES = 200  # undo steps kept per maze


@dataclass(frozen=True)
class Change:
    """Cells ``[r0:r1, c0:c1]`` (text rows, row 0 north) went from ``before`` to ``after``."""

    r0: int
    r1: int
    c0: int
    c1: int
    before: np.ndarray  # (r1 - r0, c1 - c0) bool
    after: np.ndarray

    @property
    def box(self) -> tuple[slice, slice]:
        return slice(self.r0, self.r1), slice(self.c0, self.c1)


def change_between(before: np.ndarray, after: np.ndarray) -> Change | None:
    """The :class:`Change` from grid ``before`` to grid ``after`` (``None``: no cell differs)."""
    diff = before != after
    if not diff.any():
        return None
    rows, cols = np.flatnonzero(diff.any(axis=1)), np.flatnonzero(diff.any(axis=0))
    r0, r1, c0, c1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
    return Change(r0, r1, c0, c1, before[r0:r1, c0:c1].copy(), after[r0:r1, c0:c1].copy())


class History:
    """The undo and redo stacks of one maze."""

    def __init__(self, limit: int = MAX_CHANGES) -> None:
        self.limit = limit
        self.undo: list[Change] = []
        self.redo: list[Change] = []

    def clear(self) -> None:
        self.undo.clear()
        self.redo.clear()

    def record(self, change: Change) -> None:
        """A new edit: it can be undone, and what was undone before can no longer be redone."""
        self.undo.append(change)
        del self.undo[: -self.limit]
        self.redo.clear()

    def pop_undo(self) -> Change | None:
        return self._move(self.undo, self.redo)

    def pop_redo(self) -> Change | None:
        return self._move(self.redo, self.undo)

    @staticmethod
    def _move(source: list, target: list) -> Change | None:
        """The newest change of ``source``, moved onto ``target`` (``None`` if empty)."""
        if not source:
            return None
        change = source.pop()
        target.append(change)
        return change
