"""analysis runs, hubs, representatives, game runs

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-13 19:50:17.699273
"""
from alembic import op
import sqlalchemy as sa


revision = '0003'
down_revision = '0002'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table('analysis_runs',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('concept', sa.String(length=64), nullable=False),
    sa.Column('params_json', sa.Text(), nullable=False),
    sa.Column('input_hash', sa.String(length=64), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.Column('job_id', sa.Integer(), nullable=True),
    sa.Column('match_ids_json', sa.Text(), nullable=False),
    sa.Column('n_primitives', sa.Integer(), nullable=False),
    sa.Column('n_desirable', sa.Integer(), nullable=False),
    sa.Column('n_undesirable', sa.Integer(), nullable=False),
    sa.Column('n_variables', sa.Integer(), nullable=False),
    sa.Column('n_significant', sa.Integer(), nullable=False),
    sa.Column('n_common', sa.Integer(), nullable=False),
    sa.Column('n_hubs', sa.Integer(), nullable=False),
    sa.Column('summary_json', sa.Text(), nullable=False),
    sa.Column('matrix_npz', sa.LargeBinary(), nullable=True),
    sa.ForeignKeyConstraint(['job_id'], ['jobs.id'], ondelete='SET NULL'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('analysis_runs', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_analysis_runs_concept'), ['concept'], unique=False)
        batch_op.create_index('ix_analysis_runs_input_hash', ['input_hash'], unique=False)

    op.create_table('game_runs',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('game', sa.String(length=32), nullable=False),
    sa.Column('params_json', sa.Text(), nullable=False),
    sa.Column('input_hash', sa.String(length=64), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.Column('job_id', sa.Integer(), nullable=True),
    sa.Column('match_id', sa.Integer(), nullable=True),
    sa.Column('results_json', sa.Text(), nullable=False),
    sa.ForeignKeyConstraint(['job_id'], ['jobs.id'], ondelete='SET NULL'),
    sa.ForeignKeyConstraint(['match_id'], ['matches.id'], ondelete='SET NULL'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('game_runs', schema=None) as batch_op:
        batch_op.create_index('ix_game_runs_input_hash', ['input_hash'], unique=False)

    op.create_table('hubs',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('run_id', sa.Integer(), nullable=False),
    sa.Column('source', sa.String(length=16), nullable=False),
    sa.Column('size', sa.Integer(), nullable=False),
    sa.Column('support', sa.Integer(), nullable=False),
    sa.Column('undesirable', sa.Integer(), nullable=True),
    sa.Column('specificity', sa.Float(), nullable=True),
    sa.Column('broadness', sa.Float(), nullable=True),
    sa.Column('rectangle_number', sa.Integer(), nullable=False),
    sa.Column('variables_json', sa.Text(), nullable=False),
    sa.Column('relations_json', sa.Text(), nullable=False),
    sa.Column('thresholds_json', sa.Text(), nullable=False),
    sa.ForeignKeyConstraint(['run_id'], ['analysis_runs.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('hubs', schema=None) as batch_op:
        batch_op.create_index('ix_hubs_run_size', ['run_id', 'size'], unique=False)
        batch_op.create_index('ix_hubs_run_spec', ['run_id', 'specificity'], unique=False)

    op.create_table('representatives',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('run_id', sa.Integer(), nullable=False),
    sa.Column('hub_id', sa.Integer(), nullable=True),
    sa.Column('kind', sa.String(length=16), nullable=False),
    sa.Column('name', sa.String(length=128), nullable=False),
    sa.Column('payload_json', sa.Text(), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['hub_id'], ['hubs.id'], ondelete='SET NULL'),
    sa.ForeignKeyConstraint(['run_id'], ['analysis_runs.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id')
    )
    with op.batch_alter_table('representatives', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_representatives_run_id'), ['run_id'], unique=False)



def downgrade() -> None:
    with op.batch_alter_table('representatives', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_representatives_run_id'))

    op.drop_table('representatives')
    with op.batch_alter_table('hubs', schema=None) as batch_op:
        batch_op.drop_index('ix_hubs_run_spec')
        batch_op.drop_index('ix_hubs_run_size')

    op.drop_table('hubs')
    with op.batch_alter_table('game_runs', schema=None) as batch_op:
        batch_op.drop_index('ix_game_runs_input_hash')

    op.drop_table('game_runs')
    with op.batch_alter_table('analysis_runs', schema=None) as batch_op:
        batch_op.drop_index('ix_analysis_runs_input_hash')
        batch_op.drop_index(batch_op.f('ix_analysis_runs_concept'))

    op.drop_table('analysis_runs')
