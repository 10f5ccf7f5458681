"""The supervisor: the transition table is the whole truth."""

from collections import deque

from hypothesis import given
from hypothesis import strategies as st

from sim_robot.control.supervisor import TRANSITIONS, TRIGGERS, Mode, Supervisor


def test_every_row_of_the_table_is_reachable_from_idle():
    seen, queue, used = {Mode.IDLE}, deque([Mode.IDLE]), set()
    while queue:
        mode = queue.popleft()
        for (src, trigger), dst in TRANSITIONS.items():
            if src is mode:
                used.add((src, trigger))
                if dst not in seen:
                    seen.add(dst)
                    queue.append(dst)
    assert seen == set(Mode)
    assert used == set(TRANSITIONS)


@given(st.lists(st.sampled_from(sorted(TRIGGERS)), max_size=60))
def test_no_transition_happens_outside_the_table(triggers):
    sup = Supervisor()
    for trigger in triggers:
        before = sup.mode
        changed = sup.fire(trigger, "test")
        if (before, trigger) in TRANSITIONS:
            assert changed == (before, TRANSITIONS[(before, trigger)])
        else:
            assert changed is None and sup.mode is before


def test_refusal_names_the_trigger_and_mode():
    sup = Supervisor()
    assert sup.refusal("resume") == "'resume' is not allowed in mode 'idle'"
    assert "unknown trigger" in sup.refusal("fly")


def test_estop_is_reachable_from_every_mode_and_left_only_by_reset():
    for mode in Mode:
        if mode is not Mode.ESTOP:
            assert TRANSITIONS[(mode, "estop")] is Mode.ESTOP
    assert [t for (m, t) in TRANSITIONS if m is Mode.ESTOP] == ["reset_estop"]
