"""What the console may trust of a stream's seqs (backend.stream_order), on envelopes as the
robot API parses them and bad frames as the link reads them."""

from __future__ import annotations

import json

from backend.bad_frames import BadFrame, read_frame
from backend.stream_order import SeqGap, StreamOrder


def frame(seq: int, boot: str = "b1", *, bad: bool = False) -> object:
    payload = {"session_id": "S1", "event": "mode_changed", "severity": "info", "message": ""}
    payload["data"] = {"x": "NaN"} if bad else {}
    text = json.dumps(
        {"v": 1, "seq": seq, "boot_id": boot, "robot_id": "R1", "t": "2026-12-01T09:00:00Z"}
        | {"kind": "event", "payload": payload}
    )
    item = read_frame(text.replace('"NaN"', "NaN") if bad else text)
    assert isinstance(item, BadFrame) == bad, item
    return item


def test_the_next_seq_and_replays_below_it_pass_unchanged():
    order = StreamOrder("b1", since=4)
    for seq in (5, 6, 3, 6, 7):
        item = frame(seq)
        assert order.place(item) == (item, None)


def test_a_bad_frame_keeps_its_seq_only_where_it_is_the_next():
    order = StreamOrder("b1", since=0)
    bad = frame(1, bad=True)
    assert order.place(bad) == (bad, None)
    placed, gap = order.place(frame(10**12, bad=True))
    assert gap is None and placed.seq is None and placed.boot_id == "b1"
    assert "its seq 1000000000000 is not the next of boot b1 (2)" in placed.reason
    good = frame(2)
    assert order.place(good) == (good, None), "the untrusted seq moved nothing"


def test_a_gap_of_good_envelopes_is_told_once_per_boot_and_followed():
    order = StreamOrder("b2", since=0)
    order.learn("b1", last_committed_seq=7)
    assert order.knows("b1") and not order.knows("b3")
    assert order.place(frame(9, "b1"))[1] == SeqGap("b1", expected=8, got=9)
    assert order.place(frame(12, "b1"))[1] is None, "once per boot"
    assert order.place(frame(13, "b1"))[1] is None
    assert order.place(frame(3, "b2"))[1] == SeqGap("b2", expected=1, got=3)


def test_learning_a_boot_twice_keeps_what_the_stream_has_seen():
    order = StreamOrder("b1", since=0)
    order.place(frame(1))
    order.learn("b1", last_committed_seq=0)
    assert order.place(frame(2)) == (frame(2), None)
