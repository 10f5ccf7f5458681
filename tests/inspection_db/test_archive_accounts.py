"""Accounts, sign-ins and tokens in the archive; the action audit."""

from __future__ import annotations

import hashlib
from datetime import UTC, datetime, timedelta

import pytest

import inspection_db as db

HASH = "$argon2id$v=19$m=65536,t=3,p=4$c2FsdA$aGFzaA"


def digest(secret: str) -> str:
    return hashlib.sha256(secret.encode()).hexdigest()


def later(hours: float) -> datetime:
    return datetime.now(UTC) + timedelta(hours=hours)


def sign_in(engine, account: str, secret: str, hours: float = 8) -> int:
    return db.open_sign_in(
        engine, account=account, digest=digest(secret), source="10.0.0.7", expires_at=later(hours)
    )


def test_an_account_is_stored_with_its_role_and_never_shows_its_hash(engine):
    created = db.create_account(engine, name="li.wei", role="operator", password_hash=HASH)
    assert (created.name, created.role, created.enabled) == ("li.wei", "operator", True)
    assert not hasattr(created, "password_hash")
    account, stored = db.account_with_hash(engine, "li.wei")
    assert account == created and stored == HASH
    assert db.account_with_hash(engine, "nobody") is None


def test_a_name_is_taken_once(engine):
    db.create_account(engine, name="li", role="viewer", password_hash=HASH)
    with pytest.raises(db.Conflict, match="an account named 'li' already exists"):
        db.create_account(engine, name="li", role="admin", password_hash=HASH)


@pytest.mark.parametrize("name", ["Li", "", "li wei", "-li", "x" * 65])
def test_names_are_lower_case_words(engine, name):
    with pytest.raises(db.InvalidInput, match=r"name must be 1\.\.64 of a-z"):
        db.create_account(engine, name=name, role="viewer", password_hash=HASH)


def test_role_and_hash_are_checked(engine):
    with pytest.raises(db.InvalidInput, match="role must be one of viewer, operator, admin"):
        db.create_account(engine, name="li", role="root", password_hash=HASH)
    with pytest.raises(db.InvalidInput, match="PHC-format hash string, not a password"):
        db.create_account(engine, name="li", role="viewer", password_hash="hunter2")


def test_the_last_enabled_admin_can_be_neither_demoted_nor_disabled(engine):
    db.create_account(engine, name="root", role="admin", password_hash=HASH)
    with pytest.raises(db.Conflict, match="root is the last enabled admin"):
        db.update_account(engine, "root", role="operator")
    with pytest.raises(db.Conflict, match="root is the last enabled admin"):
        db.update_account(engine, "root", enabled=False)
    db.create_account(engine, name="second", role="admin", password_hash=HASH)
    assert db.update_account(engine, "root", role="operator").role == "operator"


def test_disabling_revokes_every_sign_in_and_token_of_the_account(engine):
    db.create_account(engine, name="li", role="operator", password_hash=HASH)
    sign_in(engine, "li", "s")
    token = db.create_api_token(
        engine, account="li", label="laptop", digest=digest("t"), expires_at=None
    )
    now = datetime.now(UTC)
    assert db.find_sign_in(engine, digest("s")).state(now) == "valid"
    assert token.state(now) == "valid" and token.label == "laptop"
    db.update_account(engine, "li", enabled=False)
    session = db.find_sign_in(engine, digest("s"))
    token = db.find_api_token(engine, digest("t"))
    assert session.state(now) == token.state(now) == "account disabled"
    assert session.revoked_why == token.revoked_why == "account disabled"
    db.update_account(engine, "li", enabled=True)
    assert db.find_sign_in(engine, digest("s")).state(now) == "revoked"  # not brought back


def test_a_new_password_revokes_the_sign_ins_but_not_the_tokens(engine):
    db.create_account(engine, name="li", role="operator", password_hash=HASH)
    sign_in(engine, "li", "s")
    db.create_api_token(engine, account="li", label="ci", digest=digest("t"), expires_at=None)
    db.update_account(engine, "li", password_hash=HASH.replace("aGFzaA", "bmV3"))
    now = datetime.now(UTC)
    assert db.find_sign_in(engine, digest("s")).revoked_why == "password changed"
    assert db.find_api_token(engine, digest("t")).state(now) == "valid"


def test_a_credential_says_when_it_has_expired_or_was_revoked(engine):
    db.create_account(engine, name="li", role="viewer", password_hash=HASH)
    opened = sign_in(engine, "li", "s", hours=1)
    assert db.find_sign_in(engine, digest("s")).state(later(2)) == "expired"
    assert db.revoke_sign_in(engine, opened) is True
    assert db.revoke_sign_in(engine, opened) is False
    found = db.find_sign_in(engine, digest("s"))
    assert (found.state(datetime.now(UTC)), found.revoked_why) == ("revoked", "signed out")
    assert db.find_sign_in(engine, digest("unknown")) is None
    with pytest.raises(db.NotFound, match="no sign-in with id 999"):
        db.revoke_sign_in(engine, 999)


def test_tokens_are_listed_per_account_and_only_digests_are_accepted(engine):
    db.create_account(engine, name="li", role="viewer", password_hash=HASH)
    db.create_account(engine, name="wang", role="viewer", password_hash=HASH)
    db.create_api_token(engine, account="li", label="a", digest=digest("a"), expires_at=None)
    db.create_api_token(engine, account="wang", label="b", digest=digest("b"), expires_at=None)
    assert [t.label for t in db.list_api_tokens(engine, "li")] == ["a"]
    with pytest.raises(db.InvalidInput, match="digest must be 64 lower-case hex"):
        db.create_api_token(engine, account="li", label="c", digest="secret", expires_at=None)
    with pytest.raises(db.NotFound, match="no account named 'zhao'"):
        db.list_api_tokens(engine, "zhao")


def test_actions_are_audited_newest_first_with_role_source_and_outcome(engine):
    db.record_action(engine, action="sign_in", outcome="refused", source="10.0.0.9", account="li",
                     detail="wrong name or password")  # fmt: skip
    db.record_action(engine, action="sign_in", outcome="ok", source="10.0.0.9", account="li",
                     role="operator")  # fmt: skip
    rows = db.list_action_audit(engine, account="li")
    assert [(r.action, r.outcome, r.role) for r in rows] == [
        ("sign_in", "ok", "operator"),
        ("sign_in", "refused", None),
    ]
    assert rows[0].source == "10.0.0.9"
    with pytest.raises(db.InvalidInput, match="outcome must be one of ok, refused, error"):
        db.record_action(engine, action="sign_in", outcome="maybe", source="x")


def test_recent_sign_ins_are_the_sign_in_rows_since_a_time_oldest_first(engine):
    for hours, action, outcome in (
        (-2.0, "sign_in", "refused"),  # before the window
        (-0.5, "sign_in", "refused"),
        (-0.4, "sign_out", "ok"),  # not a sign-in
        (-0.2, "sign_in", "ok"),
    ):
        db.record_action(engine, action=action, outcome=outcome, source="10.0.0.9",
                         account="li", at=later(hours))  # fmt: skip
    rows = db.recent_sign_ins(engine, later(-1.0))
    assert [(r.action, r.outcome) for r in rows] == [("sign_in", "refused"), ("sign_in", "ok")]
    assert [r.outcome for r in db.recent_sign_ins(engine, later(-1.0), limit=1)] == ["ok"]
    with pytest.raises(db.InvalidInput, match="since must be a datetime with a UTC offset"):
        db.recent_sign_ins(engine, datetime(2026, 1, 1))


def test_commands_are_audited_with_role_source_and_credential(engine):
    audit_id = db.record_command(
        engine, robot_id="R1", issued_by="anonymous", command="estop", role=None,
        source="10.0.0.9", credential="expired session",
    )  # fmt: skip
    row = db.record_command_answer(engine, audit_id, accepted=True)
    assert (row.issued_by, row.role, row.source, row.credential) == (
        "anonymous",
        None,
        "10.0.0.9",
        "expired session",
    )
