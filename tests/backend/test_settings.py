"""The backend's settings fail fast on missing or placeholder secrets."""

from __future__ import annotations

import json
import os

import pytest
from pydantic import ValidationError

from backend.fleet import Fleet
from backend.live_hub import LiveHub
from backend.settings import Settings


def make(monkeypatch, **env: str) -> Settings:
    for key in list(os.environ):
        if key.startswith("GUARDRAIL_"):
            monkeypatch.delenv(key)
    for key, value in env.items():
        monkeypatch.setenv(f"GUARDRAIL_{key}", value)
    return Settings()


SECRET = "s" * 40


def test_session_secret_has_no_default_outside_development(monkeypatch):
    with pytest.raises(ValidationError, match="session_secret has no default in production"):
        make(monkeypatch, ENV="production")
    with pytest.raises(ValidationError, match="session_secret has no default in test"):
        make(monkeypatch, ENV="test")


def test_development_makes_a_fresh_session_secret_at_each_start(monkeypatch):
    first, second = make(monkeypatch).cookie_key, make(monkeypatch).cookie_key
    assert len(first) >= 32 and first != second


def test_placeholder_or_short_session_secret_is_refused_outside_development(monkeypatch):
    assert make(monkeypatch, SESSION_SECRET="changeme").env == "development"
    with pytest.raises(ValidationError, match="session_secret is a placeholder"):
        make(monkeypatch, SESSION_SECRET="changeme", ENV="production")
    with pytest.raises(ValidationError, match="session_secret must be 32 characters or more"):
        make(monkeypatch, SESSION_SECRET="a-real-but-short-one", ENV="production")


def test_placeholder_robot_token_is_refused_naming_the_robot(monkeypatch):
    robots = json.dumps([{"robot_id": "R1", "url": "http://10.0.0.5:8100", "token": "secret"}])
    with pytest.raises(ValidationError, match=r"robots\[R1\]\.token is a placeholder"):
        make(monkeypatch, SESSION_SECRET=SECRET, ENV="production", ROBOTS=robots)


@pytest.mark.parametrize("token", ["x", "seven77"])
def test_a_robot_token_under_8_characters_is_refused_outside_development(monkeypatch, token):
    robots = json.dumps([{"robot_id": "R1", "url": "http://10.0.0.5:8100", "token": token}])
    assert make(monkeypatch, ROBOTS=robots).robots[0].token.get_secret_value() == token
    with pytest.raises(ValidationError, match=r"robots\[R1\]\.token must be 8 characters"):
        make(monkeypatch, SESSION_SECRET=SECRET, ENV="production", ROBOTS=robots)


def test_unauthenticated_estop_is_on_unless_turned_off(monkeypatch):
    assert make(monkeypatch).anonymous_estop is True
    assert make(monkeypatch, ANONYMOUS_ESTOP="false").anonymous_estop is False


def test_robots_come_from_a_json_list(monkeypatch):
    robots = [
        {"robot_id": "R1", "url": "http://127.0.0.1:8100", "token": "t1"},
        {"robot_id": "R2", "url": "http://127.0.0.1:8101", "token": "t2"},
    ]
    settings = make(monkeypatch, ROBOTS=json.dumps(robots))
    assert [r.robot_id for r in settings.robots] == ["R1", "R2"]
    assert settings.robots[1].token.get_secret_value() == "t2"
    assert "t2" not in repr(settings)


def test_robot_url_must_be_http(monkeypatch):
    robots = json.dumps([{"robot_id": "R1", "url": "ftp://x", "token": "t"}])
    with pytest.raises(ValidationError, match="url"):
        make(monkeypatch, ROBOTS=robots)


def test_a_robot_listed_twice_is_refused(monkeypatch):
    robot = {"robot_id": "R1", "url": "http://127.0.0.1:8100", "token": "t"}
    settings = make(monkeypatch, ROBOTS=json.dumps([robot, robot]))
    with pytest.raises(ValueError, match="robot_id 'R1' is listed twice"):
        Fleet(settings, archive=None, hub=LiveHub())  # type: ignore[arg-type]


def test_a_robot_is_lost_after_the_consoles_setting_five_seconds_by_default(monkeypatch):
    assert make(monkeypatch).link_lost_after_s == 5.0
    assert make(monkeypatch, LINK_LOST_AFTER_S="12.5").link_lost_after_s == 12.5
    with pytest.raises(ValidationError, match="link_lost_after_s"):
        make(monkeypatch, LINK_LOST_AFTER_S="0")
