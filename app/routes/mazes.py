"""``/api/mazes``: the maze library. Bundled mazes are read-only; user mazes can be saved."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Path, Request, Response

from planner.collision import ClearanceChecker
from planner.maze import Maze

from ..schemas import (
    FieldError,
    MazeIn,
    MazeInfoOut,
    MazeList,
    MazeOut,
    MazeSaved,
    MessageOut,
    ValidationErrorOut,
    to_maze,
)
from ..store import NAME_PATTERN, StoreError, user_info
from .common import settings_of, store_of

router = APIRouter(tags=["mazes"])

Name = Annotated[
    str,
    Path(pattern=NAME_PATTERN, description="letters, digits, '_' and '-'; at most 64 characters"),
]
_ERRORS: dict = {
    404: {"model": MessageOut, "description": "no such maze"},
    422: {"model": ValidationErrorOut, "description": "invalid name or maze"},
}
_WRITE_ERRORS: dict = {
    **_ERRORS,
    403: {"model": MessageOut, "description": "bundled mazes are read-only"},
    413: {"model": ValidationErrorOut, "description": "maze over the size cap"},
    507: {"model": MessageOut, "description": "the library is full or the disk failed"},
}


@router.get("/mazes", response_model=MazeList, summary="List mazes")
def list_mazes(request: Request) -> MazeList:
    """Bundled and user mazes with their sizes (cells and metres) and default problems."""
    return MazeList(mazes=[MazeInfoOut(**m.to_dict()) for m in store_of(request).entries()])


@router.get("/mazes/{name}", response_model=MazeOut, responses=_ERRORS, summary="Get a maze")
def get_maze(name: Name, request: Request) -> MazeOut:
    """The maze file: ``resolution``, ``rows`` (``@`` wall, ``.`` free) and its defaults."""
    return MazeOut(**store_of(request).get_dict(name))


@router.put(
    "/mazes/{name}", response_model=MazeSaved, responses={201: {"model": MazeSaved},
                                                           **_WRITE_ERRORS},
    summary="Save a user maze",
)
def put_maze(name: Name, body: MazeIn, request: Request, response: Response) -> MazeSaved:
    """Create (201) or replace (200) a user maze, written atomically. ``name`` in the body is
    ignored: the URL names the maze."""
    settings = settings_of(request)
    store = store_of(request)
    if store.is_bundled(name):
        raise StoreError(403, f"maze {name!r} is bundled and read-only")
    maze = to_maze(body, cap=settings.cell_cap, loc=("body",), name=name)
    check_defaults(maze)
    created = store.put(name, maze)
    response.status_code = 201 if created else 200
    return MazeSaved(created=created, maze=MazeInfoOut(**user_info(maze, name).to_dict()))


def check_defaults(maze: Maze) -> None:
    """A ``FieldError`` if the maze's own start or goal is outside the map, inside a wall,
    or (when the maze records a robot radius) closer to a wall than that radius: a saved
    default problem must be one the planner accepts."""
    points = {f: getattr(maze, f) for f in ("start", "goal") if getattr(maze, f) is not None}
    if not points:
        return
    width, height = maze.extent
    for field, (x, y) in points.items():
        if not (0 <= x <= width and 0 <= y <= height):
            raise FieldError(
                ("body", field), f"({x:g}, {y:g}) is outside the map [0, {width:g}] x "
                f"[0, {height:g}]",
            )
    if maze.blocked.all():  # (the clearance checker cannot be built for it)
        field, (x, y) = next(iter(points.items()))
        raise FieldError(("body", field), f"({x:g}, {y:g}) is inside an obstacle: the maze "
                         "has no free cell")
    radius = maze.robot_radius or 0.0
    checker = ClearanceChecker(maze, radius)
    for field, (x, y) in points.items():
        clearance = float(checker.clearance(np.array([[x, y]]))[0])
        if clearance <= 0:
            raise FieldError(("body", field), f"({x:g}, {y:g}) is inside an obstacle")
        if clearance < radius:
            raise FieldError(
                ("body", field), f"({x:g}, {y:g}) is {clearance:.2f} m from an obstacle, "
                f"closer than the maze's robot_radius {radius:g} m",
            )


@router.delete(
    "/mazes/{name}", status_code=204, responses={**_ERRORS, 403: _WRITE_ERRORS[403]},
    summary="Delete a user maze",
)
def delete_maze(name: Name, request: Request) -> Response:
    store_of(request).delete(name)
    return Response(status_code=204)
