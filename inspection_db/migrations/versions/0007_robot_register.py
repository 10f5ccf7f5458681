"""The robot register: the robots an admin added to the console at run time.

One row per robot (id, robot-API URL, bearer token, enabled, who added and last changed
it). Independent of ``robots`` (the archive's robots heard of): dropping a register row
leaves the robot's sessions and records as they are.

Revision ID: 0007_robot_register
Revises: 0006_partitioned_archive
Create Date: 2026-12-18
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0007_robot_register"
down_revision: str | None = "0006_partitioned_archive"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "robot_register",
        sa.Column("robot_id", sa.String(length=64), nullable=False),
        sa.Column("url", sa.String(length=2048), nullable=False),
        sa.Column("token", sa.Text(), nullable=False),
        sa.Column("enabled", sa.Boolean(), nullable=False),
        sa.Column("added_by", sa.String(length=64), nullable=False),
        sa.Column("added_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_by", sa.String(length=64), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("robot_id", name=op.f("pk_robot_register")),
    )


def downgrade() -> None:
    op.drop_table("robot_register")
