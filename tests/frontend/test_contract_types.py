"""The dashboard's TypeScript contract types are generated from robot_api/schema/*.json.

The check needs only Node (no npm install): it regenerates the types in memory
and compares them with the committed ``frontend/src/contract.gen.ts``.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GENERATOR = ROOT / "frontend" / "scripts" / "gen-contract-types.mjs"
SCHEMA_DIR = ROOT / "robot_api" / "schema"
GENERATED = ROOT / "frontend" / "src" / "contract.gen.ts"


def run_generator(*args: str) -> subprocess.CompletedProcess[str]:
    node = shutil.which("node")
    assert node, "node is needed to check the dashboard's contract types"
    return subprocess.run(
        [node, str(GENERATOR), *args], capture_output=True, text=True, timeout=60, check=False
    )


def test_committed_contract_types_match_the_committed_schema():
    result = run_generator("--check")
    assert result.returncode == 0, result.stderr


def test_contract_types_carry_every_telemetry_field_and_mode():
    text = GENERATED.read_text()
    envelope = json.loads((SCHEMA_DIR / "envelope.json").read_text())
    for name in envelope["$defs"]["Telemetry"]["properties"]:
        assert f"  {name}" in text, name
    modes = envelope["$defs"]["Mode"]["enum"]
    assert "export const ModeValues = [" + ", ".join(f'"{m}"' for m in modes) + "]" in text


def test_a_changed_schema_makes_the_check_fail(tmp_path):
    schemas = tmp_path / "schema"
    shutil.copytree(SCHEMA_DIR, schemas)
    envelope = json.loads((schemas / "envelope.json").read_text())
    envelope["$defs"]["Telemetry"]["properties"]["wheel_slip"] = {"type": "number"}
    (schemas / "envelope.json").write_text(json.dumps(envelope))
    result = run_generator("--check", "--schema-dir", str(schemas), "--out", str(GENERATED))
    assert result.returncode == 1
    assert "stale" in result.stderr


def test_an_unsupported_schema_construct_is_an_error_naming_where(tmp_path):
    schemas = tmp_path / "schema"
    schemas.mkdir()
    (schemas / "odd.json").write_text(
        json.dumps({"title": "Odd", "type": "object", "properties": {"x": {"not": {}}}})
    )
    result = run_generator("--schema-dir", str(schemas), "--out", str(tmp_path / "out.ts"))
    assert result.returncode != 0
    assert "odd.json/x" in result.stderr
