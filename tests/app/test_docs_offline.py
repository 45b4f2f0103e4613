"""/docs works on a LAN without internet: the Swagger UI page loads only the server's own files; ReDoc is off."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from rendezvous.app.auth import Tokens
from rendezvous.app.clock import ManualClock
from rendezvous.app.runtime import Runtime
from rendezvous.app.server import FRONTEND_DIST, create_app
from tests.app.server_fixtures import make_settings

ATTR = re.compile(r"""\b(?:src|href)\s*=\s*["']([^"']*)["']""")
BUILT = (FRONTEND_DIST / "swagger" / "swagger-ui-bundle.js").is_file() and (FRONTEND_DIST / "index.html").is_file()


def _client(data_dir: Path, frontend_dir: Path | None) -> Any:
    settings = make_settings(data_dir)
    rt = Runtime(settings, [], clock=ManualClock(), encounter="docs", ticks=False)
    return TestClient(create_app(rt, Tokens.from_settings(settings.auth), frontend_dir=frontend_dir, udp=False))


def _assert_local(html: str) -> list[str]:
    """Every src/href of the page, each a path on this server (no scheme, no host)."""
    refs = ATTR.findall(html)
    assert "http://" not in html and "https://" not in html, html
    assert all((r.startswith("/") and not r.startswith("//")) or r.startswith("data:") for r in refs), refs
    return refs


@pytest.mark.skipif(not BUILT, reason="frontend/dist/swagger not built: run `make setup` (cd frontend; npm run build)")
def test_docs_page_loads_only_local_assets(tmp_path: Path) -> None:
    with _client(tmp_path, FRONTEND_DIST) as c:
        page = c.get("/docs")
        assert page.status_code == 200 and "text/html" in page.headers["content-type"]
        refs = _assert_local(page.text)
        assert "/docs/assets/swagger-ui-bundle.js" in refs and "/docs/assets/swagger-ui.css" in refs
        assert '"validatorUrl": null' in page.text  # no badge image from the online validator
        assert "url: '/openapi.json'" in page.text
        assert "/favicon.svg" in refs
        for ref in refs:
            got = c.get(ref)
            assert got.status_code == 200 and len(got.content) > 100, ref
        js = c.get("/docs/assets/swagger-ui-bundle.js")
        assert "javascript" in js.headers["content-type"] and b"SwaggerUIBundle" in js.content
        assert "text/css" in c.get("/docs/assets/swagger-ui.css").headers["content-type"]
        assert c.get("/").status_code == 200  # the console is still served at /


def test_docs_without_a_built_front_end_says_how_to_build(tmp_path: Path) -> None:
    with _client(tmp_path, None) as c:
        page = c.get("/docs")
        assert page.status_code == 200
        assert _assert_local(page.text) == ["/openapi.json"]
        assert "make setup" in page.text
        assert c.get("/docs/assets/swagger-ui-bundle.js").status_code == 404


def test_redoc_is_off_and_openapi_is_unchanged(tmp_path: Path) -> None:
    with _client(tmp_path, None) as c:
        assert c.get("/redoc").status_code == 404
        doc = c.get("/openapi.json")
        assert doc.status_code == 200
        paths = doc.json()["paths"]
        assert "/api/v1/events" in paths and "/docs" not in paths and "/docs/assets" not in str(paths)
