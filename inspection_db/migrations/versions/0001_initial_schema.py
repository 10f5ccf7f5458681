"""The archive's first schema: robots, routes, posts, sessions, measurements, events,
telemetry, defects and the command audit log.

Revision ID: 0001
Revises:
Create Date: 2026-12-12
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "robots",
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("first_seen_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("robot_id", name=op.f("pk_robots")),
    )
    op.create_table(
        "routes",
        sa.Column("id", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("highway_code", sa.String(length=32), nullable=False),
        sa.Column("direction", sa.String(length=32), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("chainage_origin_m", sa.Double(), nullable=False),
        sa.Column("length_m", sa.Double(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_routes")),
        sa.UniqueConstraint(
            "highway_code",
            "direction",
            "chainage_origin_m",
            name=op.f("uq_routes_highway_code_direction_chainage_origin_m"),
        ),
    )
    op.create_table(
        "command_audit",
        sa.Column("id", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("issued_by", sa.String(length=64), nullable=False),
        sa.Column("command", sa.String(length=64), nullable=False),
        sa.Column("command_id", sa.String(length=64), nullable=True),
        sa.Column("arguments", sa.JSON(), nullable=False),
        sa.Column("sent_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("answered_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("accepted", sa.Boolean(), nullable=True),
        sa.Column("reason", sa.Text(), nullable=True),
        sa.Column("answer", sa.JSON(), nullable=True),
        sa.ForeignKeyConstraint(
            ["robot_id"], ["robots.robot_id"], name=op.f("fk_command_audit_robot_id_robots")
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_command_audit")),
    )
    with op.batch_alter_table("command_audit", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_command_audit_robot_id_sent_at"), ["robot_id", "sent_at"], unique=False
        )

    op.create_table(
        "inspection_sessions",
        sa.Column("id", sa.String(length=64), nullable=False),
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("route_id", sa.BigInteger(), nullable=False),
        sa.Column("started_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("ended_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("parameters", sa.JSON(), nullable=False),
        sa.Column("standard_profile", sa.String(length=64), nullable=False),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.ForeignKeyConstraint(
            ["robot_id"], ["robots.robot_id"], name=op.f("fk_inspection_sessions_robot_id_robots")
        ),
        sa.ForeignKeyConstraint(
            ["route_id"], ["routes.id"], name=op.f("fk_inspection_sessions_route_id_routes")
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_inspection_sessions")),
    )
    with op.batch_alter_table("inspection_sessions", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_inspection_sessions_robot_id_started_at"),
            ["robot_id", "started_at"],
            unique=False,
        )

    op.create_table(
        "posts",
        sa.Column("id", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("route_id", sa.BigInteger(), nullable=False),
        sa.Column("post_number", sa.Integer(), nullable=False),
        sa.Column("chainage_m", sa.Double(), nullable=False),
        sa.ForeignKeyConstraint(["route_id"], ["routes.id"], name=op.f("fk_posts_route_id_routes")),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_posts")),
        sa.UniqueConstraint("route_id", "post_number", name=op.f("uq_posts_route_id_post_number")),
    )
    op.create_table(
        "events",
        sa.Column("id", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("boot_id", sa.String(length=64), nullable=False),
        sa.Column("seq", sa.BigInteger(), nullable=False),
        sa.Column("session_id", sa.String(length=64), nullable=True),
        sa.Column("t", sa.DateTime(timezone=True), nullable=False),
        sa.Column("event", sa.String(length=64), nullable=False),
        sa.Column("severity", sa.String(length=16), nullable=False),
        sa.Column("message", sa.Text(), nullable=False),
        sa.Column("data", sa.JSON(), nullable=False),
        sa.ForeignKeyConstraint(
            ["robot_id"], ["robots.robot_id"], name=op.f("fk_events_robot_id_robots")
        ),
        sa.ForeignKeyConstraint(
            ["session_id"],
            ["inspection_sessions.id"],
            name=op.f("fk_events_session_id_inspection_sessions"),
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_events")),
        sa.UniqueConstraint(
            "robot_id", "boot_id", "seq", name=op.f("uq_events_robot_id_boot_id_seq")
        ),
    )
    with op.batch_alter_table("events", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_events_session_id_t"), ["session_id", "t"], unique=False
        )

    op.create_table(
        "measurements",
        sa.Column("id", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("boot_id", sa.String(length=64), nullable=False),
        sa.Column("seq", sa.BigInteger(), nullable=False),
        sa.Column("session_id", sa.String(length=64), nullable=False),
        sa.Column("t", sa.DateTime(timezone=True), nullable=False),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("value", sa.Double(), nullable=False),
        sa.Column("unit", sa.String(length=8), nullable=False),
        sa.Column("chainage_m", sa.Double(), nullable=False),
        sa.Column("post_number", sa.Integer(), nullable=True),
        sa.Column("sensor", sa.String(length=64), nullable=False),
        sa.Column("quality", sa.Double(), nullable=False),
        sa.Column("verdict", sa.String(length=8), nullable=False),
        sa.Column("rule_id", sa.String(length=64), nullable=True),
        sa.ForeignKeyConstraint(
            ["session_id"],
            ["inspection_sessions.id"],
            name=op.f("fk_measurements_session_id_inspection_sessions"),
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_measurements")),
        sa.UniqueConstraint(
            "robot_id", "boot_id", "seq", name=op.f("uq_measurements_robot_id_boot_id_seq")
        ),
    )
    with op.batch_alter_table("measurements", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_measurements_session_id_chainage_m_id"),
            ["session_id", "chainage_m", "id"],
            unique=False,
        )
        batch_op.create_index(
            batch_op.f("ix_measurements_session_id_post_number"),
            ["session_id", "post_number"],
            unique=False,
        )

    op.create_table(
        "telemetry",
        sa.Column("id", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("session_id", sa.String(length=64), nullable=True),
        sa.Column("t", sa.DateTime(timezone=True), nullable=False),
        sa.Column("t_second", sa.BigInteger(), nullable=False),
        sa.Column("mode", sa.String(length=32), nullable=False),
        sa.Column("chainage_m", sa.Double(), nullable=False),
        sa.Column("speed_mps", sa.Double(), nullable=False),
        sa.Column("speed_cmd_mps", sa.Double(), nullable=False),
        sa.Column("range_m", sa.Double(), nullable=True),
        sa.Column("control_distance_m", sa.Double(), nullable=True),
        sa.Column("control_distance_target_m", sa.Double(), nullable=False),
        sa.Column("motor_current_a", sa.Double(), nullable=False),
        sa.Column("battery_soc", sa.Double(), nullable=False),
        sa.ForeignKeyConstraint(
            ["robot_id"], ["robots.robot_id"], name=op.f("fk_telemetry_robot_id_robots")
        ),
        sa.ForeignKeyConstraint(
            ["session_id"],
            ["inspection_sessions.id"],
            name=op.f("fk_telemetry_session_id_inspection_sessions"),
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_telemetry")),
        sa.UniqueConstraint("robot_id", "t_second", name=op.f("uq_telemetry_robot_id_t_second")),
    )
    with op.batch_alter_table("telemetry", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_telemetry_session_id_t_second"), ["session_id", "t_second"], unique=False
        )

    op.create_table(
        "defects",
        sa.Column("id", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("boot_id", sa.String(length=64), nullable=False),
        sa.Column("seq", sa.BigInteger(), nullable=False),
        sa.Column("session_id", sa.String(length=64), nullable=False),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("severity", sa.String(length=8), nullable=False),
        sa.Column("measurement_kind", sa.String(length=32), nullable=False),
        sa.Column("value", sa.Double(), nullable=False),
        sa.Column("threshold", sa.Double(), nullable=False),
        sa.Column("rule_id", sa.String(length=64), nullable=False),
        sa.Column("chainage_m", sa.Double(), nullable=False),
        sa.Column("post_number", sa.Integer(), nullable=True),
        sa.Column("t", sa.DateTime(timezone=True), nullable=False),
        sa.Column("acknowledged_by", sa.String(length=64), nullable=True),
        sa.Column("acknowledged_at", sa.DateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(
            ["robot_id", "boot_id", "seq"],
            ["measurements.robot_id", "measurements.boot_id", "measurements.seq"],
            name=op.f("fk_defects_robot_id_boot_id_seq_measurements"),
        ),
        sa.ForeignKeyConstraint(
            ["session_id"],
            ["inspection_sessions.id"],
            name=op.f("fk_defects_session_id_inspection_sessions"),
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_defects")),
        sa.UniqueConstraint(
            "robot_id", "boot_id", "seq", name=op.f("uq_defects_robot_id_boot_id_seq")
        ),
    )
    with op.batch_alter_table("defects", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_defects_session_id_id"), ["session_id", "id"], unique=False
        )


def downgrade() -> None:
    with op.batch_alter_table("defects", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_defects_session_id_id"))

    op.drop_table("defects")
    with op.batch_alter_table("telemetry", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_telemetry_session_id_t_second"))

    op.drop_table("telemetry")
    with op.batch_alter_table("measurements", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_measurements_session_id_post_number"))
        batch_op.drop_index(batch_op.f("ix_measurements_session_id_chainage_m_id"))

    op.drop_table("measurements")
    with op.batch_alter_table("events", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_events_session_id_t"))

    op.drop_table("events")
    op.drop_table("posts")
    with op.batch_alter_table("inspection_sessions", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_inspection_sessions_robot_id_started_at"))

    op.drop_table("inspection_sessions")
    with op.batch_alter_table("command_audit", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_command_audit_robot_id_sent_at"))

    op.drop_table("command_audit")
    op.drop_table("routes")
    op.drop_table("robots")
