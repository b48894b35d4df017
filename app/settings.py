"""Server settings: environment variables ``RRT_GPMP2_*`` (e.g. ``RRT_GPMP2_PORT=9000``)."""

from __future__ import annotations

from pathlib import Path

import platformdirs
from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from planner.core.params import MAX_TIME_LIMIT
from planner.world.maze import MAX_CELLS

from .hosts import LOOPBACK_HOSTS, TEST_HOST, trusted_names

REPO_ROOT = Path(__file__).resolve().parent.parent

# s: a job's hard timeout is its own time limit + this, after which its worker is killed
# and replaced: a plan checks its time limit between stages and LM iterations (straight
# init, 10 000 support states, 50 checks per interval: 1.8 s against a limit of 0.5 s).
# The API's default plan_grace_s, and the one for the scene.
PLAN_GRACE_S = 3.0


def default_data_dir() -> Path:
    """Where user mazes are saved: ``<user data dir>/rrt-gpmp2/mazes``."""
    return Path(platformdirs.user_data_dir("rrt-gpmp2")) / "mazes"


class Settings(BaseSettings):
    """Everything configurable about the service; defaults are safe for a laptop."""

    model_config = SettingsConfigDict(env_prefix="RRT_GPMP2_", extra="ignore")

    host: str = Field("127.0.0.1", description="bind address of the REST API")
    port: int = Field(8000, ge=0, le=65535, description="REST API port")
    viser_port: int = Field(8080, ge=0, le=65535, description="viser scene port")
    data_dir: Path = Field(default_factory=default_data_dir, description="user maze folder")
    workers: int = Field(2, ge=1, le=64, description="planner worker processes")
    queue_size: int = Field(8, ge=0, le=10_000, description="jobs that may wait for a worker")
    max_time_limit_s: float = Field(60.0, gt=0, le=MAX_TIME_LIMIT,
                                    description="cap on time_limit_s")
    plan_grace_s: float = Field(
        PLAN_GRACE_S, gt=0, le=600,
        description="hard timeout of a job = its time limit + this grace",
    )
    queue_wait_s: float = Field(
        60.0, gt=0, le=3600, description="longest wait for a free worker before a 503"
    )
    sim_time_limit_s: float = Field(
        30.0, gt=0, le=3600, description="wall-clock budget of one USV simulation"
    )
    retry_after_s: int = Field(1, ge=0, le=3600, description="Retry-After of a 503")
    max_cells: int = Field(MAX_CELLS, ge=1, description="largest maze accepted (cells)")
    max_request_bytes: int = Field(
        16 * 1024 * 1024, ge=1024, description="largest request body accepted (bytes)"
    )
    max_user_mazes: int = Field(1000, ge=0, description="how many user mazes may be saved")
    charts_dir: Path | None = Field(
        None, description="stored chart folder (default: 'charts' beside data_dir, "
        "<user data dir>/rrt-gpmp2/charts by default)")
    max_stored_charts: int = Field(100, ge=0, description="how many charts may be stored")
    max_chart_bytes: int = Field(
        16 * 1024 * 1024, ge=1024, description="largest chart upload (bytes; the request "
        "body cap max_request_bytes applies too)",
    )
    max_chart_unzipped_bytes: int = Field(
        128 * 1024 * 1024, ge=1024, description="what an uploaded zip may unpack to, in all "
        "(bytes), checked before anything is extracted",
    )
    max_chart_member_bytes: int = Field(
        64 * 1024 * 1024, ge=1024, description="what one member of an uploaded zip may "
        "unpack to (bytes)",
    )
    max_chart_members: int = Field(256, ge=1, description="members an uploaded zip may have")
    max_chart_ratio: float = Field(
        200.0, ge=1, description="how much a zip member (or the zip) over 1 MiB may be "
        "compressed, uncompressed / compressed: a zip bomb is refused before it unpacks",
    )
    chart_load_s: float = Field(
        60.0, gt=0, le=3600, description="added to a chart plan's hard timeout: reading the "
        "chart and rasterising its window (once per worker, then cached)",
    )
    worker_max_rss_mb: int = Field(
        2048, ge=64, description="a worker above this resident memory is replaced"
    )
    worker_max_memory_mb: int = Field(
        4096, ge=1024, description="each worker's address space (RLIMIT_AS): a job that "
        "needs more is answered 413 instead of swapping the machine",
    )
    trusted_hosts: list[str] = Field(
        default_factory=lambda: [*LOOPBACK_HOSTS, TEST_HOST],
        description="Host names the API and the scene answer besides the loopback names "
        "(and the bind address when it names one interface), against DNS rebinding; '*': any",
    )
    body_timeout_s: float = Field(
        10.0, gt=0, le=3600, description="longest wait for the next part of a request body "
        "(a stalled body gets 408)",
    )
    body_deadline_s: float = Field(
        30.0, gt=0, le=3600, description="longest time a whole request body may take to "
        "arrive, from the request's headers (a trickled body gets 408 and the connection closed)",
    )
    request_deadline_s: float = Field(
        30.0, gt=0, le=3600, description="`serve`: longest time a whole request, headers and "
        "body, may take to arrive, from its first byte, whether or not the app reads the body "
        "(then the connection is closed); the handling has its own limits (time_limit_s + "
        "plan_grace_s, queue_wait_s, sim_time_limit_s)",
    )
    keep_alive_s: int = Field(5, ge=1, le=3600, description="idle keep-alive connection timeout")
    max_connections: int = Field(
        256, ge=1, description="`serve`: requests served at once; more are answered 503 at once "
        "(connections still sending their headers, or idle, do not count; /api/health has "
        "a few places of its own beyond it)",
    )
    static_dir: Path = Field(REPO_ROOT / "static", description="the scene's web page")
    benchmarks_file: Path = Field(
        REPO_ROOT / "docs" / "benchmarks.md", description="served at /benchmarks"
    )

    @property
    def trusted_names(self) -> list[str]:
        """The loopback names, ``trusted_hosts`` and the bind address, in the forms a ``Host``
        header takes (the loopback names are always trusted: a page on the machine itself
        needs no rebinding)."""
        return trusted_names([*LOOPBACK_HOSTS, *self.trusted_hosts], self.host)

    @property
    def chart_dir(self) -> Path:
        """Where uploaded charts are stored: ``charts_dir``, else ``charts`` beside the maze
        folder (which holds maze files only)."""
        return self.charts_dir if self.charts_dir is not None else self.data_dir.parent / "charts"

    @property
    def cell_cap(self) -> int:
        """The maze size cap actually enforced (never above the engine's own limit)."""
        return min(self.max_cells, MAX_CELLS)
