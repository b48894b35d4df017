"""Helpers of the API tests (a uniquely named module: tests/ has other conftest files)."""

from __future__ import annotations

from app.settings import Settings


def open_rows(width: int = 20, height: int = 12) -> list[str]:
    """An empty ``width`` x ``height`` room."""
    return ["." * width] * height


def split_rows(width: int = 20, height: int = 12) -> list[str]:
    """A room cut in two by a full-height wall at column ``width // 2``: no path across."""
    half = width // 2
    return ["." * half + "@" + "." * (width - half - 1)] * height


def small_problem(**changes) -> dict:
    """A plan request on a 20 x 12 open room that every planner solves in milliseconds."""
    body = {
        "maze": {"resolution": 1.0, "rows": open_rows()},
        "start": [2.0, 2.0],
        "goal": [17.0, 9.0],
        "robot_radius": 0.5,
        "time_limit_s": 5.0,
    }
    body.update(changes)
    return body


def make_settings(tmp_path, **changes) -> Settings:
    values = {
        "data_dir": tmp_path / "mazes",
        "workers": 1,
        "queue_size": 4,
        "max_time_limit_s": 10.0,
        "plan_grace_s": 2.0,
    }
    values.update(changes)
    return Settings(**values)
