"""matches, frames and artifacts

Revision ID: 0001
Revises: 
Create Date: 2026-12-13 19:30:48.171204
"""
from alembic import op
import sqlalchemy as sa


revision = '0001'
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table('matches',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('sha256', sa.String(length=64), nullable=False),
    sa.Column('name', sa.String(length=255), nullable=False),
    sa.Column('league', sa.String(length=32), nullable=False),
    sa.Column('format', sa.String(length=32), nullable=False),
    sa.Column('format_version', sa.String(length=16), nullable=False),
    sa.Column('team_left', sa.String(length=128), nullable=False),
    sa.Column('team_right', sa.String(length=128), nullable=False),
    sa.Column('score_left', sa.Integer(), nullable=False),
    sa.Column('score_right', sa.Integer(), nullable=False),
    sa.Column('n_frames', sa.Integer(), nullable=False),
    sa.Column('frame_rate_hz', sa.Float(), nullable=False),
    sa.Column('played_at', sa.String(length=32), nullable=True),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.Column('meta_json', sa.Text(), nullable=False),
    sa.Column('size_bytes', sa.Integer(), nullable=False),
    sa.PrimaryKeyConstraint('id'),
    sa.UniqueConstraint('sha256')
    )
    with op.batch_alter_table('matches', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_matches_league'), ['league'], unique=False)
        batch_op.create_index(batch_op.f('ix_matches_team_left'), ['team_left'], unique=False)
        batch_op.create_index(batch_op.f('ix_matches_team_right'), ['team_right'], unique=False)

    op.create_table('artifacts',
    sa.Column('id', sa.Integer(), nullable=False),
    sa.Column('kind', sa.String(length=64), nullable=False),
    sa.Column('key', sa.String(length=64), nullable=False),
    sa.Column('match_id', sa.Integer(), nullable=True),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.Column('payload', sa.Text(), nullable=True),
    sa.Column('blob', sa.LargeBinary(), nullable=True),
    sa.ForeignKeyConstraint(['match_id'], ['matches.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('id'),
    sa.UniqueConstraint('kind', 'key', name='uq_artifacts_kind_key')
    )
    with op.batch_alter_table('artifacts', schema=None) as batch_op:
        batch_op.create_index('ix_artifacts_match', ['match_id'], unique=False)

    op.create_table('match_frames',
    sa.Column('match_id', sa.Integer(), nullable=False),
    sa.Column('npz', sa.LargeBinary(), nullable=False),
    sa.ForeignKeyConstraint(['match_id'], ['matches.id'], ondelete='CASCADE'),
    sa.PrimaryKeyConstraint('match_id')
    )


def downgrade() -> None:
    op.drop_table('match_frames')
    with op.batch_alter_table('artifacts', schema=None) as batch_op:
        batch_op.drop_index('ix_artifacts_match')

    op.drop_table('artifacts')
    with op.batch_alter_table('matches', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_matches_team_right'))
        batch_op.drop_index(batch_op.f('ix_matches_team_left'))
        batch_op.drop_index(batch_op.f('ix_matches_league'))

    op.drop_table('matches')
