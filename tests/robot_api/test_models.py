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


def _envelope_json(**over) -> str:
    frame = {
        "v": 1,
        "seq": 7,
        "boot_id": "b1",
        "robot_id": "r1",
        "t": "2026-12-12T10:00:00Z",
        "kind": "record",
        "payload": _record().model_dump(mode="json"),
    }
    frame.update(over)
    return json.dumps(frame)


def _describe(call) -> str:
    with pytest.raises(ValidationError) as err:
        call()
    return robot_api.describe_validation_error(err.value)


_FLOAT_FIELDS = [
    ("set_params", "params", "speed_max_mps"),
    ("set_params", "params", "target_distance_m"),
    ("set_params", "params", "dt_s"),
    ("set_params", "params", "weight_q"),
    ("set_params", "params", "weight_r"),
    ("set_params", "params", "weight_t"),
    ("set_params", "params", "joint_speed_mps"),
    ("set_params", "params", "end_speed_mps"),
    ("set_params", "params", "telemetry_hz"),
    ("start_session", "route", "start_chainage_m"),
    ("start_session", "route", "length_m"),
]


@pytest.mark.parametrize(("type_", "group", "name"), _FLOAT_FIELDS)
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_no_command_float_accepts_nan_or_infinity(type_, group, name, value):
    body: dict = {"type": type_, "command_id": "c"}
    if type_ == "start_session":
        body["session_id"] = "s"
    route = {"highway": "G30", "direction": "up", "start_chainage_m": 0.0, "length_m": 100.0}
    body[group] = ({} if group == "params" else route) | {name: value}
    detail = _describe(lambda: parse_command(body))
    assert detail == f"{group}.{name}: Input should be a finite number"


_MARK = 123456.5
"""A float that json.dumps writes as is, for a test to swap for a literal JSON lacks."""


@pytest.mark.parametrize(
    "field",
    ["chainage_m", "speed_mps", "speed_cmd_mps", "control_distance_target_m", "motor_current_a"],
)
def test_no_telemetry_float_accepts_infinity(field):
    payload = {
        "session_id": None, "mode": "idle", "chainage_m": 0.0, "speed_mps": 0.0,
        "speed_cmd_mps": 0.0, "range_m": None, "control_distance_m": None,
        "control_distance_target_m": 25.0, "motor_current_a": 0.0, "battery_soc": 1.0,
    } | {field: _MARK}  # fmt: skip
    text = _envelope_json(seq=0, kind="telemetry", payload=payload)
    text = text.replace(str(_MARK), "Infinity")
    assert _describe(lambda: parse_envelope(text)) == (
        f"payload.{field}: Input should be a finite number"
    )


@pytest.mark.parametrize(
    ("literal", "field"),
    [("NaN", "value"), ("Infinity", "chainage_m"), ("-Infinity", "value"), ("1e999", "value")],
)
def test_a_record_with_a_non_finite_literal_names_the_field(literal, field):
    payload = _record().model_dump(mode="json") | {field: _MARK}
    text = _envelope_json(payload=payload).replace(str(_MARK), literal)
    assert _describe(lambda: parse_envelope(text)) == (
        f"payload.{field}: Input should be a finite number"
    )


@pytest.mark.parametrize(
    ("body", "detail"),
    [
        (
            {"type": "estop", "command_id": "c", "reason": "stop\x00now"},
            "reason: Value error, must not contain U+0000 (NUL)",
        ),
        (
            {"type": "estop", "command_id": "c", "reason": "stop\ud800"},
            "reason: Input should be a valid string, unable to parse raw data as a unicode string",
        ),
        (
            {"type": "start_session", "command_id": "c", "session_id": "s", "scenario": "de\x00mo"},
            "scenario: Value error, must not contain U+0000 (NUL)",
        ),
        (
            {"type": "start_session", "command_id": "c", "session_id": "s", "route": {
                "highway": "G\x0030", "direction": "up", "start_chainage_m": 0, "length_m": 9}},
            "route.highway: Value error, must not contain U+0000 (NUL)",
        ),
    ],
)  # fmt: skip
def test_no_command_string_carries_nul_or_a_lone_surrogate(body, detail):
    assert _describe(lambda: parse_command(body)) == detail


def test_an_events_data_carries_neither_nul_nor_non_finite_numbers():
    event = {"session_id": None, "event": "estop", "message": "", "data": {}}
    for data, detail in (
        ({"reason": "a\x00b"}, "must not contain U+0000 (NUL) (at reason)"),
        ({"outer": {"list": [1.0, math.nan]}}, "must be finite JSON, got nan (at outer.list[1])"),
        ({"k\x00": 1}, "a key must not contain U+0000 (NUL) (at 'k\\x00')"),
    ):
        text = _envelope_json(kind="event", payload=event | {"data": data})
        assert _describe(lambda t=text: parse_envelope(t)) == f"payload.data: Value error, {detail}"
    data = {"note": "\ud800"}  # JSON text cannot hold one; a robot built in Python can
    assert _describe(lambda: robot_api.Event(**event | {"data": data})) == (
        "data: Value error, must not contain a lone surrogate (U+D800..U+DFFF) (at note)"
    )
    text = _envelope_json(kind="event", payload=event | {"message": "x\x00"})
    assert _describe(lambda: parse_envelope(text)) == (
        "payload.message: Value error, must not contain U+0000 (NUL)"
    )


@pytest.mark.parametrize(
    ("params", "detail"),
    [
        ({"dt_s": "0.2"}, "params.dt_s: Input should be a valid number"),
        ({"telemetry_hz": True}, "params.telemetry_hz: Input should be a valid number"),
        ({"horizon_steps": 20.0}, "params.horizon_steps: Input should be a valid integer"),
        ({"horizon_steps": "20"}, "params.horizon_steps: Input should be a valid integer"),
    ],
)
def test_numbers_are_never_converted_from_text_or_booleans(params, detail):
    body = {"type": "set_params", "command_id": "c", "params": params}
    assert _describe(lambda: parse_command(body)) == detail
    assert _describe(lambda: parse_command(json.dumps(body))) == detail


def test_a_number_given_as_text_in_a_record_is_refused():
    text = _envelope_json().replace('"value": 3.9', '"value": "3.9"')
    assert (
        _describe(lambda: parse_envelope(text)) == "payload.value: Input should be a valid number"
    )


def test_a_time_without_a_utc_offset_is_refused():
    text = _envelope_json(t="2026-12-12T10:00:00")
    assert _describe(lambda: parse_envelope(text)) == "t: Input should have timezone info"


@pytest.mark.parametrize(
    ("over", "detail"),
    [
        ({"seq": 2**63}, "seq: Input should be less than or equal to 9223372036854775807"),
        ({"seq": 0}, "seq: Input should be greater than or equal to 1"),
        ({"seq": 0, "kind": "event", "payload": {"session_id": None, "event": "estop"}},
         "seq: Input should be greater than or equal to 1"),
    ],
)  # fmt: skip
def test_a_durable_seq_is_a_positive_signed_64_bit_integer(over, detail):
    assert _describe(lambda: parse_envelope(_envelope_json(**over))) == detail
    assert parse_envelope(_envelope_json(seq=robot_api.MAX_SEQ)).seq == 2**63 - 1


def test_a_stream_ack_seq_fits_64_bits():
    ack = json.dumps({"type": "ack", "boot_id": "b1", "seq": 2**63})
    assert _describe(lambda: robot_api.StreamAck.model_validate_json(ack)) == (
        "seq: Input should be less than or equal to 9223372036854775807"
    )


@pytest.mark.parametrize(
    ("kind", "value", "unit"),
    [
        ("plate_thickness", 1e300, "mm"),
        ("plate_thickness", -0.1, "mm"),
        ("coating_thickness", 2000.5, "um"),
        ("centre_height", 3000.1, "mm"),
        ("post_tilt", 1e6, "deg"),
        ("post_tilt", -90.5, "deg"),
        ("post_detected", 2.0, "count"),
    ],
)
def test_an_implausible_reading_is_refused_naming_its_range(kind, value, unit):
    low, high = robot_api.PLAUSIBLE[MeasurementKind(kind)]
    detail = _describe(lambda: _record(measurement=kind, value=value, unit=unit))
    assert (
        detail
        == f"value: Value error, {kind} must be within {low:g}..{high:g} {unit}, got {value!r}"
    )


@pytest.mark.parametrize("kind", list(MeasurementKind))
def test_the_ends_of_each_plausible_range_are_accepted(kind):
    for value in robot_api.PLAUSIBLE[kind]:
        assert _record(measurement=kind, value=value, unit=robot_api.UNITS[kind]).value == value


def test_an_envelope_without_a_kind_names_the_kind_field():
    frame = json.loads(_envelope_json())
    del frame["kind"]
    detail = _describe(lambda: parse_envelope(json.dumps(frame)))
    assert detail == "kind: Unable to extract tag using discriminator 'kind'"


def test_a_command_whose_type_is_a_list_names_the_type_field():
    detail = _describe(lambda: parse_command({"type": ["estop"], "command_id": "c"}))
    assert detail.startswith("type: Input tag '['estop']' found using 'type' does not match")


@pytest.mark.parametrize(
    ("speed", "detail"),
    [
        (9, "params.speed_max_mps: Input should be less than or equal to 1.389 m/s (5 km/h)"),
        (0, "params.speed_max_mps: Input should be greater than 0 m/s (0 km/h)"),
        ("fast", "params.speed_max_mps: Input should be a valid number"),  # not a bound: as is
    ],
)  # fmt: skip
def test_a_speed_out_of_bounds_names_its_limit_in_km_per_hour_not_float_digits(speed, detail):
    command = {"type": "set_params", "command_id": "c1", "params": {"speed_max_mps": speed}}
    assert _describe(lambda: robot_api.parse_command(command)) == detail


@pytest.mark.parametrize("value", [0, 1.5, 1e10, "1700000000", "18/12/2026"])
def test_a_session_date_is_iso_text_never_a_number_read_as_unix_seconds(value):
    body = {"type": "start_session", "command_id": "c1", "session_id": "s1", "session_date": value}
    with pytest.raises(ValidationError, match="session_date"):
        parse_command(json.dumps(body))
    body["session_date"] = "2026-12-18T09:00:00Z"
    assert parse_command(json.dumps(body)).session_date == datetime(2026, 12, 18, 9, tzinfo=UTC)
