"""The archive's errors, so callers can map them to answers (400, 404, 409) at their edge.

::

    ArchiveError
    ├── InvalidInput (ValueError)      a caller's argument is out of range; names the field
    ├── NotFound (LookupError)         a session, route or defect id that is not stored
    ├── Conflict                       the request contradicts what is stored
    └── RuleFileError (ValueError)     a standard-profile rule file is malformed
"""

from __future__ import annotations

__all__ = ["ArchiveError", "Conflict", "InvalidInput", "NotFound", "RuleFileError"]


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
