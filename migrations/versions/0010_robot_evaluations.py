"""BC policies evaluated on the robot: ``robot_evaluations`` and their trials.

An evaluation stores its targets, the checksum of the models it plays and the seed of its
trial order; each trial its place in that order, the trajectory played and the landing the
experimenter typed (or that the throw was skipped), so an interrupted evaluation resumes.

Revision ID: 0010
Revises: 0009
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

from demoshape.store.types import UTCDateTime

revision = "0010"
down_revision = "0009"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "robot_evaluations",
        sa.Column("id", sa.Integer(), primary_key=True),
        sa.Column("study_id", sa.Integer(), sa.ForeignKey("studies.id"), nullable=False),
        sa.Column("test_set", sa.String(length=200), nullable=False),
        sa.Column("targets", sa.JSON(), nullable=False),
        sa.Column("seed", sa.Integer(), nullable=False),
        sa.Column("models_dir", sa.Text(), nullable=False),
        sa.Column("models_checksum", sa.String(length=64), nullable=False),
        sa.Column("robot_url", sa.String(length=300), nullable=False),
        sa.Column("created_at", UTCDateTime(), nullable=False),
        sa.Column("completed_at", UTCDateTime(), nullable=True),
    )
    op.create_index("ix_robot_evaluations_study_id", "robot_evaluations", ["study_id"])
    op.create_table(
        "robot_evaluation_trials",
        sa.Column("id", sa.Integer(), primary_key=True),
        sa.Column(
            "evaluation_id",
            sa.Integer(),
            sa.ForeignKey("robot_evaluations.id"),
            nullable=False,
        ),
        sa.Column("position", sa.Integer(), nullable=False),
        sa.Column("task", sa.String(length=40), nullable=False),
        sa.Column("condition", sa.String(length=40), nullable=False),
        sa.Column("target_m", sa.Float(), nullable=False),
        sa.Column("joints", sa.JSON(), nullable=False),
        sa.Column("beyond_limits_rad", sa.Float(), nullable=False),
        sa.Column("played_at", UTCDateTime(), nullable=True),
        sa.Column("outcome", sa.String(length=20), nullable=True),
        sa.Column("landing_m", sa.Float(), nullable=True),
        sa.Column("entered_at", UTCDateTime(), nullable=True),
        sa.UniqueConstraint("evaluation_id", "position"),
    )
    op.create_index(
        "ix_robot_evaluation_trials_evaluation_id", "robot_evaluation_trials", ["evaluation_id"]
    )


def downgrade() -> None:
    op.drop_index("ix_robot_evaluation_trials_evaluation_id", "robot_evaluation_trials")
    op.drop_table("robot_evaluation_trials")
    op.drop_index("ix_robot_evaluations_study_id", "robot_evaluations")
    op.drop_table("robot_evaluations")
