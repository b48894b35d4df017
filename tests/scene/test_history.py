"""Undo / redo bookkeeping (app/scene/history.py): changes as bounding boxes, two stacks."""

from __future__ import annotations

import numpy as np

from app.scene.history import History, change_between


def test_a_change_is_the_bounding_box_of_the_cells_that_differ() -> None:
    a = np.zeros((6, 8), bool)
    b = a.copy()
    b[1, 2] = b[3, 5] = True
    ch = change_between(a, b)
    assert ch is not None and (ch.r0, ch.r1, ch.c0, ch.c1) == (1, 4, 2, 6)
    np.testing.assert_array_equal(ch.after, b[1:4, 2:6])
    assert change_between(a, a.copy()) is None


def test_a_new_edit_clears_redo_and_the_history_is_bounded() -> None:
    h = History(limit=3)
    a = np.zeros((2, 2), bool)
    changes = []
    for k in range(4):
        b = a.copy()
        b.flat[k] = True
        changes.append(change_between(a, b))
        h.record(changes[-1])
    assert h.undo == changes[1:]
    assert h.pop_undo() is changes[3] and h.redo == [changes[3]]
    h.record(changes[0])
    assert not h.redo and h.pop_redo() is None
