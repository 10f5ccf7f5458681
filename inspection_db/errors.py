"""The archive's errors, so callers can map them to answers (400, 404, 409) at their edge.

::

    ArchiveError
    ├── InvalidInput (ValueError)      a caller's argument is out of range; names the field
    ├── NotFound (LookupError)         a session, route or defect id that is not stored
    ├── Conflict                       the request contradicts what is stored
    ├── RuleFileError (ValueError)     a standard-profile rule file is malformed
    └── ArchiveUnavailable             the database is locked, busy or away for now: the
                                       same call may succeed later (:func:`unavailable`)
"""

from __future__ import annotations

import sqlite3

from sqlalchemy.exc import DBAPIError, OperationalError

__all__ = [
    "ArchiveError",
    "ArchiveUnavailable",
    "Conflict",
    "InvalidInput",
    "NotFound",
    "RuleFileError",
    "unavailable",
]

_SQLITE_HELD = ("database is locked", "database table is locked", "database is busy")


class ArchiveError(Exception):
    """Base of every error the archive raises on purpose."""


class InvalidInput(ArchiveError, ValueError):
    """An argument is missing, of the wrong type or outside its allowed range."""


class NotFound(ArchiveError, LookupError):
    """The id names nothing stored in the archive."""


class Conflict(ArchiveError):
    """The request contradicts stored state (session already ended, defect already acknowledged)."""


class RuleFileError(ArchiveError, ValueError):
    """A rule file of a standard profile is malformed; the message names file and key."""


class ArchiveUnavailable(ArchiveError):
    """The database did not take the call now: SQLite's write lock held by another process
    past the busy timeout, a PostgreSQL server restarting, crashed or refusing connections.
    Nothing of the call is written; the same call may succeed later."""


def unavailable(exc: BaseException) -> bool:
    """Whether ``exc`` (an SQLAlchemy error) says the database is away for now rather than
    that the call is wrong: SQLite locked or busy, a PostgreSQL connection lost or refused.

    SQLite reports other faults (``no such table``, a full disk) as ``OperationalError``
    too, so only its lock messages count; psycopg's ``OperationalError`` is the server or
    the connection (shutdown, crash recovery, refused), never the statement.
    """
    if isinstance(exc, DBAPIError) and exc.connection_invalidated:
        return True
    if not isinstance(exc, OperationalError):
        return False
    if isinstance(exc.orig, sqlite3.OperationalError):
        return any(text in str(exc.orig) for text in _SQLITE_HELD)
    return True
