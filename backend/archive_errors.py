"""The archive's errors as HTTP answers: bad input 422, unknown id 404, contradiction 409,
the database locked or away for now 503."""

from __future__ import annotations

from collections.abc import Awaitable
from typing import TypeVar

from fastapi import FastAPI, HTTPException, Request, status
from fastapi.responses import JSONResponse

import inspection_db as db

__all__ = ["answer_archive_errors", "answered"]

T = TypeVar("T")

_STATUS = (
    (db.InvalidInput, status.HTTP_422_UNPROCESSABLE_CONTENT),
    (db.NotFound, status.HTTP_404_NOT_FOUND),
    (db.Conflict, status.HTTP_409_CONFLICT),
    (db.ArchiveUnavailable, status.HTTP_503_SERVICE_UNAVAILABLE),
)


async def answered(act: Awaitable[T]) -> T:
    """``act``'s result, an archive error raised as its HTTP answer: for the routes whose
    dependency audits the outcome (``Acknowledger``), which sees HTTP answers as refusals."""
    try:
        return await act
    except db.ArchiveError as exc:
        for error, code in _STATUS:
            if isinstance(exc, error):
                raise HTTPException(code, str(exc)) from exc
        raise


def answer_archive_errors(app: FastAPI) -> None:
    """Map :class:`inspection_db.ArchiveError` raised in any route to its answer."""
    for error, code in _STATUS:

        async def handler(_request: Request, exc: Exception, code: int = code) -> JSONResponse:
            return JSONResponse({"detail": str(exc)}, status_code=code)

        app.add_exception_handler(error, handler)
