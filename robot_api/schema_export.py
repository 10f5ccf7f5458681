"""Export the contract as JSON Schema into ``robot_api/schema/``.

``python -m robot_api.schema_export`` rewrites the files; a test fails when the
committed files and the models drift apart, so firmware writers in other
languages can trust them.
"""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import TypeAdapter

from robot_api.acks import Ack
from robot_api.commands import Command
from robot_api.errors import ErrorBody
from robot_api.stream import Envelope, RobotInfo, StreamAck

__all__ = ["SCHEMA_DIR", "render_schemas", "write_schemas"]

SCHEMA_DIR = Path(__file__).resolve().parent / "schema"

_MODELS = {
    "command": Command,
    "ack": Ack,
    "envelope": Envelope,
    "stream_ack": StreamAck,
    "robot_info": RobotInfo,
    "error": ErrorBody,
}


def render_schemas() -> dict[str, str]:
    """File name → JSON Schema text, for every top-level message of the contract."""
    out = {}
    for name, model in _MODELS.items():
        schema = TypeAdapter(model).json_schema(mode="serialization")
        schema = {
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": f"guardrail-robot-api/v1/{name}.json",
            "title": schema.get("title", name),
            **{k: v for k, v in schema.items() if k != "title"},
        }
        out[f"{name}.json"] = json.dumps(schema, indent=2, sort_keys=True) + "\n"
    return out


def write_schemas(directory: Path = SCHEMA_DIR) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in render_schemas().items():
        path = directory / name
        path.write_text(text)
        written.append(path)
    return written


if __name__ == "__main__":
    for path in write_schemas():
        print(path)
