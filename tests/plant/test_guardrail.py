"""Seeded defects on panels and posts."""

import numpy as np

from sim_robot.plant import DefectConfig, ExplicitDefect, GuardrailConfig
from sim_robot.plant.guardrail import build_guardrail

COUNTS = {"thin_plate": 3, "thin_zinc": 2, "missing_zinc": 1, "low_beam": 2, "high_beam": 1}
COUNTS |= {"tilted_post": 3, "missing_post": 2}


def _build(seed=1, **defects):
    config = GuardrailConfig(defects=DefectConfig(**defects))
    return build_guardrail(config, 1000.0, 400.0, np.random.default_rng(seed))


def test_seeded_defect_counts_are_as_configured():
    panels, posts, _ = _build(counts=COUNTS)
    found = {}
    for item in (*panels, *posts):
        for kind in item.defects:
            found[kind] = found.get(kind, 0) + 1
    assert found == COUNTS


def test_defective_values_are_outside_the_nominal_band():
    panels, posts, _ = _build(counts=COUNTS)
    for p in panels:
        if "thin_plate" in p.defects:
            assert p.thickness_mm < 3.6
        if "thin_zinc" in p.defects or "missing_zinc" in p.defects:
            assert p.coating_um < 60.0
        if "low_beam" in p.defects:
            assert p.centre_height_mm < 570.0
    for p in posts:
        if "tilted_post" in p.defects:
            assert abs(p.tilt_deg) >= 4.0
        assert p.missing == ("missing_post" in p.defects)


def test_same_seed_same_defects_and_another_seed_moves_them():
    def where(seed):
        panels, posts, _ = _build(seed=seed, counts=COUNTS)
        return [(i.index, i.defects) for i in (*panels, *posts) if i.defects]

    assert where(1) == where(1)
    assert where(1) != where(2)


def test_explicit_defect_lands_on_the_nearest_post():
    _, posts, _ = _build(explicit=(ExplicitDefect("missing_post", 1041.0),))
    assert [p.position_m for p in posts if p.missing] == [1040.0]
