"""The contract's models accept what the protocol allows and name the field of what it does not."""

import json
import math
from datetime import UTC, datetime

import pytest
from pydantic import ValidationError

import robot_api
from robot_api import (
    SPEED_LIMIT_MPS,
    InspectionRecord,
    MeasurementKind,
    Mode,
    RecordEnvelope,
    StartSession,
    Telemetry,
    TelemetryEnvelope,
    parse_command,
    parse_envelope,
)


def test_package_exports_exactly_its_public_names():
    public = {n for n in dir(robot_api) if not n.startswith("_")}
    modules = {
        "acks",
        "commands",
        "common",
        "errors",
        "events",
        "log_lines",
        "records",
        "stream",
        "telemetry",
        "version",
        "schema_export",
    }
    assert public - modules == set(robot_api.__all__)


def test_command_union_picks_the_model_by_type():
    cmd = parse_command('{"type": "start_session", "command_id": "c-1", "session_id": "s-1"}')
    assert isinstance(cmd, StartSession)
    assert cmd.standard_profile == "cn"


def test_unknown_command_type_is_rejected_naming_the_tag():
    with pytest.raises(ValidationError) as err:
        parse_command({"type": "fly", "command_id": "c-1"})
    assert "fly" in str(err.value)


def test_speed_bound_above_five_km_per_hour_is_refused_naming_the_field():
    with pytest.raises(ValidationError) as err:
        parse_command({"type": "set_params", "command_id": "c", "params": {"speed_max_mps": 1.5}})
    assert "params.speed_max_mps" in str(err.value)
    assert pytest.approx(1.3889, abs=1e-4) == SPEED_LIMIT_MPS


def test_unknown_field_is_an_error_not_ignored():
    with pytest.raises(ValidationError) as err:
        parse_command({"type": "pause", "command_id": "c", "speeed": 1})
    assert "speeed" in str(err.value)


@pytest.mark.parametrize("bad_id", ["", "a b", "x" * 65, "../etc"])
def test_identifiers_are_url_and_file_safe(bad_id):
    with pytest.raises(ValidationError):
        parse_command({"type": "pause", "command_id": bad_id})


def _record(**over):
    fields = dict(
        session_id="s1",
        measurement="plate_thickness",
        value=3.9,
        unit="mm",
        chainage_m=12.0,
        post_number=3,
        sensor="laser_v_dual",
        quality=0.95,
    )
    fields.update(over)
    return InspectionRecord(**fields)


def test_record_unit_must_match_its_kind():
    assert _record().measurement is MeasurementKind.PLATE_THICKNESS
    with pytest.raises(ValidationError, match="must be 'mm'"):
        _record(unit="um")


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_record_value_must_be_finite(value):
    with pytest.raises(ValidationError, match="finite"):
        _record(value=value)


def test_envelope_round_trips_through_json_by_kind():
    t = datetime(2026, 12, 12, 10, 0, tzinfo=UTC)
    env = RecordEnvelope(seq=7, boot_id="b1", robot_id="r1", t=t, payload=_record())
    back = parse_envelope(env.model_dump_json())
    assert back == env
    tel = TelemetryEnvelope(
        seq=0,
        boot_id="b1",
        robot_id="r1",
        t=t,
        payload=Telemetry(
            session_id=None,
            mode=Mode.IDLE,
            chainage_m=0.0,
            speed_mps=0.0,
            speed_cmd_mps=0.0,
            range_m=None,
            control_distance_m=None,
            control_distance_target_m=25.0,
            motor_current_a=0.0,
            battery_soc=1.0,
        ),
    )
    assert isinstance(parse_envelope(tel.model_dump_json()), TelemetryEnvelope)


def test_envelope_of_unknown_kind_is_rejected():
    frame = {
        "v": 1,
        "seq": 1,
        "boot_id": "b",
        "robot_id": "r",
        "t": "2026-01-01T00:00:00Z",
        "kind": "gossip",
        "payload": {},
    }
    with pytest.raises(ValidationError):
        parse_envelope(json.dumps(frame))


def test_command_errors_read_as_field_paths_without_the_union_tag():
    with pytest.raises(ValidationError) as err:
        parse_command({"type": "set_params", "command_id": "c", "params": {"horizon_steps": 5}})
    assert robot_api.describe_validation_error(err.value).startswith("params.horizon_steps: ")
    with pytest.raises(ValidationError) as err:
        parse_command({"type": "fly", "command_id": "c"})
    assert robot_api.describe_validation_error(err.value).startswith("type: ")
