"""The guardrail itself: W-beam panels, posts, splice joints and seeded defects.

Splices sit at posts (every ``panel_length_m``); reinforced stretches add a
mid-span post without a splice. Every splice has a height step drawn from the
scenario's range. Defects are drawn per panel or post from a seeded generator, or
placed explicitly by chainage. Nominal values follow JT/T 281 / JTG D81 (see
docs/plant.md): 4 mm plate, ≈ 85 µm average zinc, 600 mm beam centre height.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "DEFECT_KINDS",
    "DefectConfig",
    "ExplicitDefect",
    "GuardrailConfig",
    "Joint",
    "Panel",
    "Post",
    "build_guardrail",
]

PANEL_DEFECTS = ("thin_plate", "thin_zinc", "missing_zinc", "low_beam", "high_beam")
POST_DEFECTS = ("tilted_post", "missing_post")
DEFECT_KINDS = PANEL_DEFECTS + POST_DEFECTS


@dataclass(frozen=True, slots=True)
class ExplicitDefect:
    """A defect placed by hand at the panel or post nearest ``chainage_m``."""

    kind: str
    chainage_m: float


@dataclass(frozen=True, slots=True)
class DefectConfig:
    """How many defects of each kind to seed, plus hand-placed ones."""

    counts: dict[str, int] = field(default_factory=dict)
    explicit: tuple[ExplicitDefect, ...] = ()


@dataclass(frozen=True, slots=True)
class GuardrailConfig:
    """Nominal guardrail and its joint steps."""

    panel_length_m: float = 4.0
    reinforced: tuple[tuple[float, float], ...] = ()
    """Stretches (start, end) by chainage with a post every half panel."""
    joint_step_mm: tuple[float, float] = (0.0, 5.0)
    """Uniform range of the splice height step, up in the direction of travel."""
    plate_thickness_mm: float = 4.0
    coating_um: float = 90.0
    centre_height_mm: float = 600.0
    defects: DefectConfig = field(default_factory=DefectConfig)


@dataclass(frozen=True, slots=True)
class Panel:
    """One W-beam panel between two splices (positions are chainages, m)."""

    index: int
    start_m: float
    end_m: float
    thickness_mm: float
    coating_um: float
    centre_height_mm: float
    defects: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Post:
    """One post; a missing post has no steel to echo or lean."""

    index: int
    position_m: float
    tilt_deg: float
    missing: bool = False
    defects: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Joint:
    """A splice joint: the next panel's edge stands ``step_m`` above the current one."""

    index: int
    position_m: float
    step_m: float


def _assign(kind: str, rng: np.random.Generator, values: dict) -> None:
    """Turn one nominal panel/post value dict into the defective one."""
    if kind == "thin_plate":
        values["thickness_mm"] *= rng.uniform(0.80, 0.88)
    elif kind == "thin_zinc":
        values["coating_um"] = rng.uniform(35.0, 58.0)
    elif kind == "missing_zinc":
        values["coating_um"] = rng.uniform(0.0, 8.0)
    elif kind == "low_beam":
        values["centre_height_mm"] -= rng.uniform(40.0, 80.0)
    elif kind == "high_beam":
        values["centre_height_mm"] += rng.uniform(40.0, 80.0)
    elif kind == "tilted_post":
        values["tilt_deg"] = float(rng.choice((-1.0, 1.0)) * rng.uniform(4.0, 9.0))
    elif kind == "missing_post":
        values["missing"] = True
    values["defects"] = (*values["defects"], kind)


def build_guardrail(
    config: GuardrailConfig, start_m: float, length_m: float, rng: np.random.Generator
) -> tuple[tuple[Panel, ...], tuple[Post, ...], tuple[Joint, ...]]:
    """Lay panels, posts and joints from chainage ``start_m`` and seed the defects."""
    n_panels = max(1, int(np.ceil(length_m / config.panel_length_m - 1e-9)))
    panel_vals = []
    for i in range(n_panels):
        start = start_m + i * config.panel_length_m
        panel_vals.append(
            {
                "index": i,
                "start_m": start,
                "end_m": min(start + config.panel_length_m, start_m + length_m),
                "thickness_mm": config.plate_thickness_mm * (1.0 + rng.uniform(0.0, 0.03)),
                "coating_um": config.coating_um + rng.normal(0.0, 6.0),
                "centre_height_mm": config.centre_height_mm + rng.normal(0.0, 4.0),
                "defects": (),
            }
        )
    positions = [start_m + i * config.panel_length_m for i in range(n_panels + 1)]
    for lo, hi in config.reinforced:
        positions += [
            p + config.panel_length_m / 2
            for p in positions[:n_panels]
            if lo <= p + config.panel_length_m / 2 <= hi
        ]
    positions = sorted(p for p in set(positions) if p <= start_m + length_m + 1e-9)
    post_vals = [
        {
            "index": i,
            "position_m": p,
            "tilt_deg": float(rng.normal(0.0, 0.4)),
            "missing": False,
            "defects": (),
        }
        for i, p in enumerate(positions)
    ]
    lo_mm, hi_mm = config.joint_step_mm
    joints = tuple(
        Joint(
            index=i - 1,
            position_m=start_m + i * config.panel_length_m,
            step_m=float(rng.uniform(lo_mm, hi_mm)) / 1e3,
        )
        for i in range(1, n_panels)
    )
    for kind, count in sorted(config.defects.counts.items()):
        pool = panel_vals if kind in PANEL_DEFECTS else post_vals[1:-1] or post_vals
        picks = rng.choice(len(pool), size=min(count, len(pool)), replace=False)
        for j in sorted(int(p) for p in picks):
            _assign(kind, rng, pool[j])
    for defect in config.defects.explicit:
        if defect.kind in PANEL_DEFECTS:
            pool, key = panel_vals, "start_m"
            target = defect.chainage_m - config.panel_length_m / 2
        else:
            pool, key, target = post_vals, "position_m", defect.chainage_m
        nearest = min(pool, key=lambda v, k=key, t=target: abs(v[k] - t))
        _assign(defect.kind, rng, nearest)
    return (
        tuple(Panel(**v) for v in panel_vals),
        tuple(Post(**v) for v in post_vals),
        joints,
    )
