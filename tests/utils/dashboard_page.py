"""Open the dashboard in a browser context as an operator's link does (browser tests)."""

from __future__ import annotations

import re
from contextlib import contextmanager

__all__ = ["dashboard_page"]


@contextmanager
def dashboard_page(browser, backend, *, hold_live_link: bool = False):
    """A dashboard page signed in through the URL fragment, as the demo's link does.

    The Viser iframe is not loaded: software WebGL on two cores would slow every
    other check; the 3D view has its own tests and the iframe's URL is checked.
    ``hold_live_link`` answers the live WebSocket with silence, so the console never
    hears of its robots (a page that has just opened, or a link still reconnecting).
    """
    context = browser.new_context(viewport={"width": 1600, "height": 1000})
    context.route(f"http://127.0.0.1:{backend.viser_port}/**", lambda route: route.abort())
    page = context.new_page()
    if hold_live_link:
        page.route_web_socket(re.compile(r"/api/live"), lambda ws: None)
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(f"{backend.url}/#token={backend.operator_token}")
    try:
        yield page
    finally:
        context.close()
    assert not errors, f"the dashboard threw: {errors}"
