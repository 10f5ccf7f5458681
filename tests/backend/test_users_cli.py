"""``python -m backend users``: the first admin, and accounts, from the command line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import httpx
from argon2 import PasswordHasher

import inspection_db as db
from tests.utils.backend_process import BackendProcess

ROOT = Path(__file__).resolve().parents[2]


def users(url: str, *args: str, stdin: str = "") -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if not k.startswith("GUARDRAIL_")}
    return subprocess.run(
        [sys.executable, "-m", "backend", "users", "--archive-url", url, *args],
        cwd=ROOT, input=stdin, capture_output=True, text=True, timeout=60, env=env,
    )  # fmt: skip


def test_the_first_admin_is_made_on_the_command_line_and_signs_in(tmp_path):
    url = f"sqlite:///{tmp_path / 'archive.sqlite'}"
    made = users(url, "add", "root", "--role", "admin", "--password-stdin",
                 stdin="a long enough password\n")  # fmt: skip
    assert made.returncode == 0, made.stderr
    assert made.stdout == "added root (admin)\n"
    with BackendProcess(tmp_path, robots=[], database_url=url) as backend:
        reply = httpx.post(
            f"{backend.url}/api/auth/login",
            json={"name": "root", "password": "a long enough password"},
        )
        assert reply.json()["role"] == "admin"
    engine = db.make_engine(url)
    try:
        first = db.list_action_audit(engine)[-1]
        _account, stored = db.account_with_hash(engine, "root")
    finally:
        engine.dispose()
    assert (first.action, first.target, first.source) == ("account_created", "root", "command line")
    # argon2id with RFC 9106's low-memory profile (64 MiB, 3 passes), never the password
    assert stored.startswith("$argon2id$v=19$m=65536,t=3,")
    assert "a long enough password" not in stored
    assert PasswordHasher().verify(stored, "a long enough password")
    assert first.account.endswith("(command line)")


def test_a_generated_password_is_shown_once_and_no_default_exists(tmp_path):
    url = f"sqlite:///{tmp_path / 'archive.sqlite'}"
    no_terminal = users(url, "add", "li", "--role", "operator")
    assert no_terminal.returncode == 2
    assert (
        "no terminal to ask on: use --password-stdin or --generate-password" in no_terminal.stderr
    )
    made = users(url, "add", "li", "--role", "operator", "--generate-password")
    assert made.returncode == 0, made.stderr
    password = made.stdout.splitlines()[1].removeprefix("password (shown once): ")
    assert len(password) >= 20
    listed = users(url, "list")
    assert listed.stdout.split()[:3] == ["li", "operator", "enabled"]
    assert password not in listed.stdout


def test_short_passwords_duplicates_and_the_last_admin_are_refused(tmp_path):
    url = f"sqlite:///{tmp_path / 'archive.sqlite'}"
    short = users(url, "add", "root", "--role", "admin", "--password-stdin", stdin="short\n")
    assert (short.returncode, short.stderr) == (
        2, "error: password must be 12..1024 characters, got 5\n"
    )  # fmt: skip
    assert users(url, "add", "root", "--role", "admin", "--generate-password").returncode == 0
    again = users(url, "add", "root", "--role", "viewer", "--generate-password")
    assert again.stderr == "error: an account named 'root' already exists\n"
    last = users(url, "disable", "root")
    assert last.stderr == "error: root is the last enabled admin; make another admin first\n"
    assert users(url, "set-role", "root", "admin").returncode == 0
    reset = users(url, "set-password", "root", "--generate-password")
    assert reset.stdout.startswith("password of root set; its browser sessions are ended\n")
