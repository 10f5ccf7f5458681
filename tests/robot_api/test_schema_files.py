"""The committed JSON Schema files are exactly what the models generate."""

from robot_api.schema_export import SCHEMA_DIR, render_schemas


def test_committed_schema_files_match_the_models():
    rendered = render_schemas()
    on_disk = {p.name: p.read_text() for p in SCHEMA_DIR.glob("*.json")}
    assert set(on_disk) == set(rendered), "run python -m robot_api.schema_export"
    for name, text in rendered.items():
        assert on_disk[name] == text, f"{name} drifted: run python -m robot_api.schema_export"


def test_command_schema_names_every_command_type():
    text = render_schemas()["command.json"]
    for kind in (
        "start_session",
        "pause",
        "resume",
        "stop",
        "estop",
        "reset_estop",
        "set_params",
        "heartbeat",
    ):
        assert f'"const": "{kind}"' in text
