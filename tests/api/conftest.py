"""Fixtures of the API tests: apps on temporary data dirs, small mazes, a TestClient."""

from __future__ import annotations

import warnings
from collections.abc import Iterator

import pytest

warnings.filterwarnings("ignore", message=".*httpx2.*")  # starlette's TestClient notice

from api_helpers import make_settings  # noqa: E402
from fastapi.testclient import TestClient  # noqa: E402

from app.main import create_app  # noqa: E402
from app.settings import Settings  # noqa: E402


@pytest.fixture(scope="session")
def api_settings(tmp_path_factory) -> Settings:
    return make_settings(tmp_path_factory.mktemp("api"), workers=2, queue_size=8)


@pytest.fixture(scope="session")
def api_app(api_settings):
    return create_app(api_settings)


@pytest.fixture(scope="session")
def client(api_app) -> Iterator[TestClient]:
    """One app (2 workers) for the whole session: spawning workers is the slow part."""
    with TestClient(api_app) as c:
        yield c


@pytest.fixture
def data_dir(api_settings):
    return api_settings.data_dir
