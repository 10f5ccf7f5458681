"""The register, defects, condition and audit API over a real backend and a seeded archive."""

from __future__ import annotations

from datetime import datetime, timedelta

import httpx
import pytest

from tests.utils.archives import CONDITION_POSTS as POSTS
from tests.utils.archives import YEAR, ZINC
from tests.utils.archives import seed_yearly_inspections as seed
from tests.utils.backend_process import BackendProcess

HEADER = "highway,direction,kind,chainage_m,length_m,label\n"


@pytest.fixture(scope="module")
def backend(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("condition-api")
    url = f"sqlite:///{workdir / 'archive.sqlite'}"
    seed(url)
    with BackendProcess(workdir, robots=[], database_url=url) as proc:
        yield proc


def get(backend, path: str, **params) -> httpx.Response:
    """A read, as the viewer's account."""
    headers = backend.auth_as("viewer")
    return httpx.get(f"{backend.url}{path}", params=params, headers=headers, timeout=10)


def post(backend, path: str, **kwargs) -> httpx.Response:
    """An act, as the operator's account."""
    return httpx.post(f"{backend.url}{path}", headers=backend.auth, timeout=10, **kwargs)


def _panel_of_post(backend, post: int) -> dict:
    panels = get(backend, "/api/assets", highway="G30", direction="up", kind="panel",
                 chainage_min=1200.0 + 4.0 * post, chainage_max=1200.0 + 4.0 * post)  # fmt: skip
    (panel,) = panels.json()["data"]
    return panel


def test_the_register_built_by_the_sessions_pages_along_the_road(backend):
    seen, after = [], None
    while True:
        params = {"highway": "G30", "direction": "up", "kind": "post", "limit": 15}
        page = get(backend, "/api/assets", **params | ({"after": after} if after else {})).json()
        seen += [a["chainage_m"] for a in page["data"]]
        if (after := page["next"]) is None:
            break
    assert seen == [1204.0 + 4.0 * i for i in range(POSTS)]


def test_an_asset_has_its_history_with_the_loss_rate_and_projected_failure(backend):
    panel = _panel_of_post(backend, 7)
    body = get(backend, f"/api/assets/{panel['id']}").json()
    coating = next(h for h in body["history"] if h["kind"] == "coating_thickness")
    assert [p["mean"] for p in coating["points"]] == list(ZINC)
    assert coating["trend"]["status"] == "ok"
    assert coating["trend"]["loss_per_year"] == pytest.approx(10.0)
    assert (coating["trend"]["reason_code"], coating["trend"]["reason_params"]) == (None, {})
    # The plate does not wear here: no rate, and why, as a code a dashboard words itself.
    plate = next(h for h in body["history"] if h["kind"] == "plate_thickness")["trend"]
    assert (plate["status"], plate["reason_code"]) == ("not enough data", "no_change")
    assert plate["reason"] == "the readings do not change"
    fail = next(c for c in coating["crossings"] if c["limit"]["severity"] == "fail")
    # 90 - 10 t = 61 at t = 2.9 years after the first inspection.
    at = datetime.fromisoformat(fail["projected_at"])
    first = datetime.fromisoformat(coating["points"][0]["t"])
    assert at - first == pytest.approx(2.9 * YEAR, abs=timedelta(minutes=1))
    assert get(backend, "/api/assets/99999").status_code == 404


def test_the_condition_strip_ranks_what_fails_and_filters_by_months(backend):
    params = {"highway": "G30", "direction": "up", "chainage_min": 1200, "chainage_max": 1400}
    strip = get(backend, "/api/condition/strip", **params).json()
    assert strip["session_id"] == "Y3"
    coating = next(s for s in strip["series"] if s["kind"] == "coating_thickness")
    assert len(coating["points"]) == POSTS
    assert {lim["threshold"] for lim in coating["limits"]} == {61.0, 85.0}
    worst = [(w["chainage_m"], w["kind"], w["failing_now"]) for w in strip["worst"]]
    assert worst == [(1228.0, "coating_thickness", True), (1276.0, "plate_thickness", True)]
    assert strip["ranked"] >= len(strip["worst"])
    # A list cut at ``worst`` says so: how many were ranked.
    top = get(backend, "/api/condition/strip", **params, worst=1).json()
    assert top["worst"] == strip["worst"][:1] and top["ranked"] == strip["ranked"] > 1
    soon = get(backend, "/api/condition/strip", **params, fails_within_months=6).json()
    assert [w["chainage_m"] for w in soon["worst"]] == [1228.0, 1276.0]
    too_long = get(backend, "/api/condition/strip", **params | {"chainage_max": 99_000})
    assert too_long.status_code == 422
    assert too_long.json()["detail"].startswith("chainage_max_m must be from chainage_min_m")


def test_defects_list_filter_and_page_and_a_repair_ends_one(backend):
    everything = get(backend, "/api/defects", highway="G30").json()
    assert [(d["chainage_m"], d["kind"]) for d in everything["data"]] == [
        (1228.0, "thin_coating"),
        (1276.0, "thin_plate"),
    ]
    first = get(backend, "/api/defects", highway="G30", limit=1).json()
    rest = get(backend, "/api/defects", highway="G30", after=first["next"]).json()
    assert [d["id"] for d in first["data"] + rest["data"]] == [d["id"] for d in everything["data"]]
    plate = get(backend, "/api/defects", rule_id="cn.plate.loss_over_10pct").json()["data"]
    (thin,) = plate
    assert (thin["readings"], thin["worst_value"], thin["unit"]) == (4, 3.2, "mm")
    assert get(backend, "/api/defects", chainage_min=1250, severity="fail").json()["data"] == plate
    detail = get(backend, f"/api/defects/{thin['id']}").json()
    assert [e["session_id"] for e in detail["evidence"]] == ["Y0", "Y1", "Y2", "Y3"]
    operator = backend.accounts["operator"].name
    repaired = post(backend, f"/api/defects/{thin['id']}/repair",
                    json={"kind": "replacement", "note": "new panel"})  # fmt: skip
    assert repaired.status_code == 200, repaired.text
    assert (repaired.json()["state"], repaired.json()["repair"]["repaired_by"]) == (
        "repaired",
        operator,
    )
    again = post(backend, f"/api/defects/{thin['id']}/repair", json={"kind": "repair"})
    assert again.status_code == 409
    bad = post(backend, f"/api/defects/{thin['id']}/repair", json={"kind": "paint"})
    assert bad.status_code == 422
    assert get(backend, "/api/defects", state="nonsense").status_code == 422
    audit = get(backend, "/api/audit", action="repair").json()["data"]
    assert [(e["person"], e["subject"]) for e in audit] == [(operator, "replacement")]


def test_a_register_import_with_a_bad_row_is_refused_naming_it_and_nothing_is_imported(backend):
    def count() -> int:
        body = get(backend, "/api/assets", highway="G5", direction="down", limit=1000).json()
        return len(body["data"])

    csv = HEADER + "G5,down,post,K3+000,,\nG5,down,post,3004,,\nG5,down,post,30x4,,\n"
    reply = post(backend, "/api/assets/register.csv", content=csv)
    assert reply.status_code == 422
    assert reply.json()["detail"].startswith("row 4, chainage_m: '30x4' is not a chainage")
    assert count() == 0
    duplicate = HEADER + "G5,down,post,3000,,\nG5,down,post,3000.4,,\n"
    reply = post(backend, "/api/assets/register.csv", content=duplicate)
    assert reply.status_code == 422
    assert reply.json()["detail"].startswith("row 3, chainage_m: post at K3+000.4 duplicates row 2")
    assert count() == 0
    unauthorised = httpx.post(f"{backend.url}/api/assets/register.csv", content=duplicate)
    assert unauthorised.status_code == 401
    viewer = backend.auth_as("viewer")
    read_only = httpx.post(f"{backend.url}/api/assets/register.csv", content=duplicate,
                           headers=viewer)  # fmt: skip
    assert read_only.status_code == 403
    good = HEADER + "G5,down,post,3000,,P1\nG5,down,panel,3000,4,\n"
    assert post(backend, "/api/assets/register.csv", content=good).json() == {
        "posts": 1,
        "panels": 1,
    }
    exported = get(backend, "/api/assets/register.csv", highway="G5").text
    assert exported == HEADER + "G5,down,post,3000.0,,P1\nG5,down,panel,3000.0,4.0,\n"


def test_an_acknowledged_defect_is_in_the_audit_with_its_person(backend):
    (coating,) = get(backend, "/api/defects", kind="thin_coating").json()["data"]
    acked = post(backend, f"/api/defects/{coating['id']}/acknowledge", json={"note": "paint"})
    assert acked.status_code == 200, acked.text
    operator = backend.accounts["operator"].name
    audit = get(backend, "/api/audit", person=operator, action="defect_acknowledged").json()
    assert [(e["subject_id"], e["detail"]["note"]) for e in audit["data"]] == [
        (coating["id"], "paint")
    ]


def test_the_report_compares_the_session_with_the_previous_inspection(backend):
    html = get(backend, "/api/sessions/Y3/report.html").text
    section = html.split("<h2>Compared with the previous inspection</h2>")[1].split("<h2>")[0]
    assert "Session Y2 of" in section
    assert "K1+228.0 70.00 → 60.00" in section  # panel 7's zinc, then and now
    assert "No earlier session" in get(backend, "/api/sessions/Y0/report.html").text


def test_an_alignment_import_is_refused_naming_row_and_field_and_nothing_is_stored(backend):
    header = "chainage_m,easting_m,northing_m,height_m\n"
    bad = header + "1200,500000,3400000,80\n1210,500010,3400000,80\n1220,500020,north,80\n"
    reply = post(backend, "/api/assets/alignment", params={"highway": "G30"}, content=bad)
    assert reply.status_code == 422
    assert reply.json()["detail"] == (
        "row 4, northing_m: must be a finite number of metres, got 'north'; nothing was imported"
    )
    missing = get(backend, "/api/assets/alignment", highway="G30")
    assert (missing.status_code, missing.json()["detail"]) == (
        404, "highway: no alignment imported for 'G30'",
    )  # fmt: skip
    viewer = backend.auth_as("viewer")
    refused = httpx.post(f"{backend.url}/api/assets/alignment", params={"highway": "G30"},
                         content=bad, headers=viewer)  # fmt: skip
    assert refused.status_code == 403
    good = bad.replace(",north,", ",3400000,")
    reply = post(backend, "/api/assets/alignment", params={"highway": "G30"}, content=good)
    assert reply.status_code == 200, reply.text
    assert reply.json()["stations"] == 3
    stored = get(backend, "/api/assets/alignment", highway="G30").json()
    assert stored["stations"][2] == [1220.0, 500020.0, 3400000.0, 80.0]


def test_with_no_robot_the_default_stretch_is_the_road_of_the_archives_latest_inspection(
    backend,
):
    stretch = get(backend, "/api/condition/default-stretch").json()["stretch"]
    assert (stretch["source"], stretch["session_id"], stretch["robot_id"]) == (
        "archive",
        "Y3",
        "R9",
    )
    assert (stretch["highway"], stretch["direction"]) == ("G30", "up")
    # The road its readings cover: the 40 posts from K1+204, 4 m apart.
    assert 1200.0 <= stretch["chainage_min"] <= 1204.0
    assert 1356.0 <= stretch["chainage_max"] <= 1400.0
    lo, hi = stretch["chainage_min"], stretch["chainage_max"]
    strip = get(backend, "/api/condition/strip", highway="G30", direction="up",
                chainage_min=lo, chainage_max=hi)  # fmt: skip
    assert strip.json()["session_id"] == "Y3"
