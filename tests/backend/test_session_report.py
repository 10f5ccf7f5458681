"""The report's rendering: chainage labels, escaping, an empty defect list."""

from datetime import UTC, datetime

from backend.session_report import chainage_label, render_report

SESSION = {
    "id": "S<1>",
    "robot_id": "R&D",
    "route": {"highway_code": "G30", "direction": "up", "chainage_origin_m": 12000.0,
              "length_m": 400.0},
    "started_at": "2026-12-13T01:00:00+00:00",
    "ended_at": None,
    "status": "running",
    "standard_profile": "china-jtt281-jtgd81",
    "measurements": 0, "warnings": 0, "fails": 0, "defects": 0, "unacknowledged_defects": 0,
    "rejected_records": 0, "posts_inspected": 0, "chainage_min_m": None, "chainage_max_m": None,
}  # fmt: skip


def test_chainage_labels_are_highway_kilometre_posts():
    assert chainage_label(12000.0, 16.25) == "K12+016.2"
    assert chainage_label(999.0, 1.5) == "K1+000.5"
    assert chainage_label(0.0, None) == "—"


def test_text_from_the_archive_is_escaped_and_an_empty_run_says_so():
    html = render_report(SESSION, [], [], datetime(2026, 12, 13, tzinfo=UTC))
    assert "S&lt;1&gt;" in html and "R&amp;D" in html and "S<1>" not in html
    assert '<td colspan="9">none</td>' in html
    assert "— (still open)" in html and "2026-12-13 01:00:00 UTC" in html
