"""The robot register in the archive: entries without their token, checks naming the field,
a duplicate id refused, and a removed robot's archive kept."""

from __future__ import annotations

from dataclasses import asdict

import pytest
from archive_support import BOOT

import inspection_db as db

TOKEN = "register-token-5c1d9e"


def add(engine, robot_id="R7", **kw):
    fields = {"url": "http://10.0.0.7:8100", "token": TOKEN, "by": "test-admin"} | kw
    return db.add_robot(engine, robot_id=robot_id, **fields)


def test_an_entry_is_stored_and_shown_without_its_token(engine):
    row = add(engine, url="http://10.0.0.7:8100/")
    assert (row.robot_id, row.url, row.enabled, row.added_by) == (
        "R7",
        "http://10.0.0.7:8100",
        True,
        "test-admin",
    )
    assert row.token_hint == TOKEN[-2:]
    assert TOKEN not in repr(db.list_register(engine)) and TOKEN not in str(asdict(row))
    assert db.registered_robot(engine, "R7")[1] == TOKEN


def test_a_robot_id_registered_twice_is_a_conflict(engine):
    add(engine)
    with pytest.raises(db.Conflict, match="robot_id 'R7' is registered already"):
        add(engine)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("robot_id", "R 7", "robot_id must be"),
        ("robot_id", "", "robot_id must be"),
        ("url", "ftp://10.0.0.7", "url must start with http:// or https://"),
        ("url", "http://", "url has no host"),
        ("url", "http://me:pw@10.0.0.7:8100", "url must not hold a user or password"),
        ("token", "short", "token must be 8 characters or more"),
        ("token", "changeme", "token is a placeholder"),
    ],
)
def test_bad_input_is_refused_naming_the_field(engine, field, value, message):
    fields = {"robot_id": "R7", "url": "http://10.0.0.7:8100", "token": TOKEN} | {field: value}
    with pytest.raises(db.InvalidInput, match=message) as refused:
        db.add_robot(engine, by="test-admin", **fields)
    assert value not in str(refused.value) or field != "token"
    assert db.list_register(engine) == []


def test_an_update_changes_only_what_it_names_and_who_changed_it(engine):
    add(engine)
    row = db.update_robot(engine, "R7", enabled=False, by="other-admin")
    assert (row.enabled, row.url, row.added_by, row.updated_by) == (
        False,
        "http://10.0.0.7:8100",
        "test-admin",
        "other-admin",
    )
    assert row.updated_at >= row.added_at
    assert db.enabled_robots(engine) == []
    db.update_robot(engine, "R7", token="another-token-99", enabled=True, by="test-admin")
    ((entry, token),) = db.enabled_robots(engine)
    assert (entry.robot_id, token, entry.token_hint) == ("R7", "another-token-99", "99")
    with pytest.raises(db.NotFound):
        db.update_robot(engine, "R8", enabled=True, by="test-admin")
    with pytest.raises(db.InvalidInput, match="nothing to change"):
        db.update_robot(engine, "R7", by="test-admin")


def test_removing_a_robot_keeps_its_archive(engine, session, make_event):
    """``session`` is the archive's robot ``ROBOT``'s: registered, then removed."""
    add(engine, robot_id=session.robot_id)
    db.ingest(engine, [make_event(1)])
    removed = db.remove_robot(engine, session.robot_id)
    assert removed.robot_id == session.robot_id
    assert db.list_register(engine) == []
    assert db.get_session(engine, session.id).robot_id == session.robot_id
    assert db.last_committed_seq(engine, session.robot_id, BOOT) == 1
    with pytest.raises(db.NotFound):
        db.remove_robot(engine, session.robot_id)
