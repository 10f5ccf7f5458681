"""The console's people: sign-in and sign-out, who a request comes from, personal tokens,
account management, and the audit of all of it.

An async façade over :mod:`inspection_db`'s accounts and credentials, like
:class:`backend.archive.Archive` over its records: writes go through the archive's one
writer thread, password hashing to a worker thread (argon2 takes a tenth of a second and
64 MiB; the event loop, and with it the e-stop path, never waits for it).

Nothing secret is logged or audited: a failed sign-in under a name that is no account is
recorded without the name (people type their password into the name box).
"""

from __future__ import annotations

import asyncio
import logging
import math
import time
from datetime import UTC, datetime, timedelta

import inspection_db as db
from backend.archive import Archive
from backend.auth_crypto import (
    TOKEN_PREFIX,
    digest,
    generate_password,
    hash_password,
    new_secret,
    new_token,
    sign,
    unsign,
    verify_password,
)
from backend.auth_limits import FailureThrottle
from backend.person import ANONYMOUS, Person, may
from backend.settings import Settings

__all__ = ["Accounts", "Refused"]

log = logging.getLogger("backend.accounts")

_STALE_DETAIL = {
    "none": "sign in first",
    "invalid session": "this sign-in is not valid here; sign in again",
    "expired session": "your sign-in has expired; sign in again",
    "revoked session": "your sign-in was ended (signed out, or by an admin); sign in again",
    "disabled account": "this account is disabled",
    "invalid token": "invalid bearer token",
    "expired token": "this token has expired",
    "revoked token": "this token was revoked",
}


class Refused(Exception):
    """A request the people's rules refuse: ``status`` and ``detail`` become the answer."""

    def __init__(self, status: int, detail: str, *, retry_after_s: int | None = None) -> None:
        super().__init__(detail)
        self.status, self.detail, self.retry_after_s = status, detail, retry_after_s


_COUNTED_FAILURES = ("wrong password", "unknown name")
"""The refused sign-ins that count against a name and an address (not a throttled one, nor
a disabled account's)."""
_RESTORE_WINDOW_S = 3600.0


def why_not_signed_in(person: Person) -> str:
    """What a 401 tells the person, from how their credential failed."""
    return _STALE_DETAIL.get(person.credential, "sign in first")


def _credential(kind: str, state: str) -> str:
    return "disabled account" if state == "account disabled" else f"{state} {kind}"


class Accounts:
    def __init__(self, archive: Archive, settings: Settings) -> None:
        self._archive = archive
        self._engine = archive.engine
        self._key = settings.cookie_key
        self.session_ttl = timedelta(seconds=settings.session_ttl_s)
        self.by_name = FailureThrottle(free=5, base_s=5.0, cap_s=300.0)
        self.by_source = FailureThrottle(free=20, base_s=5.0, cap_s=300.0)

    async def restore_throttles(self) -> int:
        """Replay the audit's recent sign-ins into the throttles, so that a restart does not
        forgive a guesser; the number of failures replayed. The last
        ``_RESTORE_WINDOW_S`` is enough: past a dozen failures in a row the wait is at its
        cap anyway. A name that is no account was audited without the name: only its
        source address is throttled again (there is no account to guess into)."""
        wall, mono = datetime.now(UTC), time.monotonic()
        since = wall - timedelta(seconds=_RESTORE_WINDOW_S)
        rows = await self._archive.read(db.recent_sign_ins, self._engine, since)
        replayed = 0
        for row in rows:
            at = row.at if row.at.tzinfo is not None else row.at.replace(tzinfo=UTC)
            when = mono - (wall - at).total_seconds()
            if row.outcome == "ok" and row.account is not None:
                self.by_name.succeeded(row.account)
            elif row.outcome == "refused" and row.detail in _COUNTED_FAILURES:
                self.by_source.failed(row.source, at=when)
                if row.account is not None:
                    self.by_name.failed(row.account, at=when)
                replayed += 1
        if replayed:
            log.info("sign-in throttle: %d recent failures replayed from the audit", replayed)
        return replayed

    # -- sign-in ---------------------------------------------------------------------------

    async def sign_in(self, name: str, password: str, source: str) -> tuple[Person, str, datetime]:
        """The person, the cookie's value and its expiry; :class:`Refused` (401, 429) if not."""
        wait = max(self.by_name.wait_s(name), self.by_source.wait_s(source))
        found = await self._archive.read(db.account_with_hash, self._engine, name)
        known = found[0].name if found else None
        if wait > 0:
            seconds = math.ceil(wait)
            log.warning("sign-in throttled for %s from %s", known or "an unknown name", source)
            await self.audit(None, "sign_in", "refused", source, account=known,
                             detail=f"throttled for {seconds} s")  # fmt: skip
            raise Refused(
                429,
                f"too many failed sign-ins; try again in {seconds} s",
                retry_after_s=seconds,
            )
        matches = await asyncio.to_thread(verify_password, found[1] if found else None, password)
        if not matches or found is None:
            self.by_name.failed(name)
            self.by_source.failed(source)
            why = "wrong password" if found else "unknown name"
            log.warning("sign-in refused for %s from %s: %s", known or "-", source, why)
            await self.audit(None, "sign_in", "refused", source, account=known, detail=why)
            raise Refused(401, "wrong name or password")
        account = found[0]
        if not account.enabled:
            log.warning("sign-in refused for %s from %s: account disabled", known, source)
            await self.audit(None, "sign_in", "refused", source, account=known,
                             detail="account disabled")  # fmt: skip
            raise Refused(403, "this account is disabled")
        self.by_name.succeeded(name)
        secret = new_secret()
        expires = datetime.now(UTC) + self.session_ttl
        sign_in_id = await self._archive.write(
            db.open_sign_in,
            self._engine,
            account=account.name,
            digest=digest(secret),
            source=source,
            expires_at=expires,
        )
        person = Person(account.name, account.role, source, "session", sign_in_id)
        log.info("%s (%s) signed in from %s", account.name, account.role, source)
        await self.audit(person, "sign_in", "ok", source)
        return person, sign(self._key, secret), expires

    async def sign_out(self, person: Person) -> None:
        if person.credential != "session" or person.credential_id is None:
            raise Refused(
                400,
                "sign-out ends a browser session; revoke a token with DELETE /api/auth/tokens/{id}",
            )
        await self._archive.write(db.revoke_sign_in, self._engine, person.credential_id)
        log.info("%s signed out from %s", person.name, person.source)
        await self.audit(person, "sign_out", "ok", person.source)

    async def identify(self, *, cookie: str | None, bearer: str | None, source: str) -> Person:
        """Who sends this request. A bearer token wins over the cookie. Without a valid
        credential the person has no role, and ``credential`` says what was wrong."""
        if bearer is not None:
            kind = "token"
            found = None
            if bearer.startswith(TOKEN_PREFIX):
                found = await self._archive.read(db.find_api_token, self._engine, digest(bearer))
        elif cookie is not None:
            kind = "session"
            secret = unsign(self._key, cookie)
            found = None
            if secret is not None:
                found = await self._archive.read(db.find_sign_in, self._engine, digest(secret))
        else:
            return Person(ANONYMOUS, None, source, "none")
        if found is None:
            return Person(ANONYMOUS, None, source, f"invalid {kind}")
        state = found.state(datetime.now(UTC))
        if state != "valid":
            return Person(found.account.name, None, source, _credential(kind, state), found.id)
        return Person(found.account.name, found.account.role, source, kind, found.id)

    # -- personal tokens -------------------------------------------------------------------

    async def create_token(
        self, person: Person, label: str, valid_days: int | None, account: str | None = None
    ) -> tuple[db.CredentialRow, str]:
        """A new token of ``person``'s own account (or, for an admin, of ``account``); the
        secret is returned once, here."""
        owner = account or person.name
        if owner != person.name and not may(person.role, "admin"):
            raise Refused(403, "only an admin makes tokens of other accounts")
        secret = new_token()
        expires = None if valid_days is None else datetime.now(UTC) + timedelta(days=valid_days)
        row = await self._archive.write(
            db.create_api_token,
            self._engine,
            account=owner,
            label=label,
            digest=digest(secret),
            expires_at=expires,
        )
        await self.audit(person, "token_created", "ok", person.source, target=f"token {row.id}",
                         detail=f"{label!r} of {owner}")  # fmt: skip
        return row, secret

    async def tokens(self, name: str) -> list[db.CredentialRow]:
        return await self._archive.read(db.list_api_tokens, self._engine, name)

    async def revoke_token(self, person: Person, token_id: int) -> db.CredentialRow:
        """Revoke a token of ``person``'s own, or any token for an admin."""
        try:
            row = await self._archive.read(db.get_api_token, self._engine, token_id)
        except db.NotFound:
            row = None
        if row is None or (row.account.name != person.name and not may(person.role, "admin")):
            raise Refused(404, f"no token with id {token_id} that you may revoke")
        why = "revoked" if row.account.name == person.name else f"revoked by {person.name}"
        await self._archive.write(db.revoke_api_token, self._engine, token_id, why=why)
        await self.audit(person, "token_revoked", "ok", person.source, target=f"token {token_id}",
                         detail=f"of {row.account.name}")  # fmt: skip
        return await self._archive.read(db.get_api_token, self._engine, token_id)

    # -- accounts (admins, and the command line) -------------------------------------------

    async def users(self) -> list[db.AccountRow]:
        return await self._archive.read(db.list_accounts, self._engine)

    async def add_user(
        self, actor: Person, name: str, role: str, password: str | None
    ) -> tuple[db.AccountRow, str | None]:
        """A new account; without a password one is generated and returned (once)."""
        generated = None if password is not None else generate_password()
        password_hash = await asyncio.to_thread(hash_password, password or generated)
        row = await self._changed(
            actor, "account_created", name, role,
            db.create_account, self._engine, name=name, role=role, password_hash=password_hash,
        )  # fmt: skip
        return row, generated

    async def change_user(
        self,
        actor: Person,
        name: str,
        *,
        role: str | None = None,
        enabled: bool | None = None,
        password: str | None = None,
    ) -> db.AccountRow:
        password_hash = None
        if password is not None:
            password_hash = await asyncio.to_thread(hash_password, password)
        changes = [
            f"role {role}" if role else "",
            {True: "enabled", False: "disabled", None: ""}[enabled],
            "password set" if password else "",
        ]
        return await self._changed(
            actor, "account_changed", name, ", ".join(c for c in changes if c),
            db.update_account, self._engine, name,
            role=role, enabled=enabled, password_hash=password_hash,
        )  # fmt: skip

    async def _changed(
        self, actor: Person, action: str, subject: str, detail: str, fn, /, *args, **kw
    ):
        """Run an account change and audit it, refused or done."""
        try:
            row = await self._archive.write(fn, *args, **kw)
        except (db.InvalidInput, db.Conflict, db.NotFound) as exc:
            await self.audit(actor, action, "refused", actor.source, target=subject[:64],
                             detail=str(exc))  # fmt: skip
            raise
        log.info("%s by %s from %s: %s %s", action, actor.name, actor.source, subject, detail)
        await self.audit(actor, action, "ok", actor.source, target=subject, detail=detail)
        return row

    # -- the audit -------------------------------------------------------------------------

    async def audit(
        self,
        person: Person | None,
        action: str,
        outcome: str,
        source: str,
        *,
        account: str | None = None,
        target: str | None = None,
        detail: str | None = None,
    ) -> None:
        await self._archive.write(
            db.record_action,
            self._engine,
            action=action,
            outcome=outcome,
            source=source,
            account=person.name if person else account,
            role=person.role if person else None,
            target=target,
            detail=detail,
        )
