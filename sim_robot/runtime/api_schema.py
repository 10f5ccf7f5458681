"""The robot's OpenAPI document: what every path answers and what ``/v1/commands`` takes.

FastAPI cannot see a request body the endpoint reads itself (every endpoint with a body
does, to check the token first and answer 413 before reading on, and 400 for text that is
not JSON), nor the error answers
raised as :class:`~sim_robot.runtime.server.ApiError`. Both are declared here, so that a
client generated from the document, or a fuzzer reading it, knows the contract's answers.
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from pydantic import BaseModel, TypeAdapter

from robot_api import Command, ErrorBody

__all__ = ["COMMAND_REQUEST_BODY", "ERRORS_OF", "api_schema", "request_body"]

_REF = "#/components/schemas/{model}"
_COMMAND_SCHEMA = TypeAdapter(Command).json_schema(ref_template=_REF)
_ERROR = {"model": ErrorBody}

COMMAND_REQUEST_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "content": {
            "application/json": {
                "schema": {k: v for k, v in _COMMAND_SCHEMA.items() if k != "$defs"}
            }
        },
    }
}
"""``POST /v1/commands``'s body: one command of ``robot_api/schema/command.json``."""


def request_body(model: type[BaseModel]) -> dict[str, Any]:
    """An endpoint's required JSON body of ``model`` (a flat model: no ``$defs``)."""
    schema = model.model_json_schema(ref_template=_REF)
    return {"requestBody": {"required": True, "content": {"application/json": {"schema": schema}}}}


ERRORS_OF: dict[str, dict[int | str, dict[str, Any]]] = {
    "info": {401: _ERROR},
    "commands": {
        400: _ERROR,
        401: _ERROR,
        409: _ERROR,
        413: _ERROR,
        422: _ERROR,
    },
    "sim": {400: _ERROR, 401: _ERROR, 413: _ERROR, 422: _ERROR},
}
"""The error answers (§4.4) of each endpoint, by the name the server gives it."""


def api_schema(app: FastAPI) -> dict[str, Any]:
    """The app's OpenAPI document with the command models among its schemas (made once)."""
    if app.openapi_schema is None:
        schema = get_openapi(title=app.title, version=app.version, routes=app.routes)
        components = schema.setdefault("components", {}).setdefault("schemas", {})
        components.update(_COMMAND_SCHEMA.get("$defs", {}))
        app.openapi_schema = schema
    return app.openapi_schema
