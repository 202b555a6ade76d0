"""learn runs and their links (matches, analysis runs, hubs, strategies)

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-24 22:40:00.000000

A learn run (``matchlab learn``, thesis Fig. 5.4) plays matches, abstracts them, builds
strategies and plays them again; ``learn_links`` ties each stored match, analysis run, hub and
strategy to the run (and generation) that made it.
"""
from alembic import op
import sqlalchemy as sa


revision = '0004'
down_revision = '0003'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table('learn_runs',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.Column('job_id', sa.Integer(), nullable=True),
    sa.Column('params_json', sa.Text(), nullable=False),
    sa.Column('opponent', sa.String(length=64), nullable=False),
    sa.Column('start', sa.String(length=32), nullable=False),
    sa.Column('learnt_strategy_id', sa.Integer(), nullable=True),
    sa.Column('report_json', sa.Text(), nullable=False),
    sa.ForeignKeyConstraint(['job_id'], ['jobs.id'], ondelete='SET NULL'),
    sa.ForeignKeyConstraint(['learnt_strategy_id'], ['artifacts.id'], ondelete='SET NULL'),
    sa.PrimaryKeyConstraint('id')
    )
    op.create_table('learn_links',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('run_id', sa.Integer(), nullable=False),
    sa.Column('kind', sa.String(length=16), nullable=False),
    sa.Column('generation', sa.Integer(), nullable=True),
    sa.Column('seed', sa.Integer(), nullable=True),
    sa.Column('match_id', sa.Integer(), nullable=True),
    sa.Column('analysis_id', sa.Integer(), nullable=True),
    sa.Column('hub_id', sa.Integer(), nullable=True),
    sa.Column('strategy_id', sa.Integer(), nullable=True),
    sa.ForeignKeyConstraint(['run_id'], ['learn_runs.id'], ondelete='CASCADE'),
    sa.ForeignKeyConstraint(['match_id'], ['matches.id'], ondelete='CASCADE'),
    sa.ForeignKeyConstraint(['analysis_id'], ['analysis_runs.id'], ondelete='CASCADE'),
    sa.ForeignKeyConstraint(['hub_id'], ['hubs.id'], ondelete='CASCADE'),
    sa.ForeignKeyConstraint(['strategy_id'], ['artifacts.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('learn_links', schema=None) as batch_op:
        batch_op.create_index('ix_learn_links_run', ['run_id', 'kind'], unique=False)


def downgrade() -> None:
    with op.batch_alter_table('learn_links', schema=None) as batch_op:
        batch_op.drop_index('ix_learn_links_run')
    op.drop_table('learn_links')
    op.drop_table('learn_runs')
