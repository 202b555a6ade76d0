from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from matchlab.api.app import create_app
from matchlab.settings import Settings
from servers import LiveServer


@pytest.fixture()
def settings(tmp_path) -> Settings:
    return Settings(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'api.sqlite'}",
                    token="test-token", max_upload_bytes=40 * 1024 * 1024)


@pytest.fixture()
def client(settings):
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
        yield c


@pytest.fixture()
def live(settings):
    with LiveServer(settings) as server:
        yield server
