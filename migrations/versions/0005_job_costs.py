"""job costs, quotas and peak memory; clips leave the database

Revision ID: 0005
Revises: 0004
Create Date: 2027-01-08 10:00:00.000000

Jobs record who submitted them (a quota per client), their place in the queue, what they were
expected to cost and the peak memory of the process that ran them. Replay clips are files in
the data directory now (matchlab.viewer.clips): the clip artifacts kept as blobs in the
database are dropped; a clip asked for again is made again by POST.
"""
from alembic import op
import sqlalchemy as sa


revision = '0005'
down_revision = '0004'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('jobs', schema=None) as batch_op:
        batch_op.add_column(sa.Column('client', sa.String(length=128), nullable=True))
        batch_op.add_column(sa.Column('priority', sa.Integer(), nullable=False, server_default='0'))
        batch_op.add_column(sa.Column('estimate_json', sa.Text(), nullable=True))
        batch_op.add_column(sa.Column('peak_rss_bytes', sa.BigInteger(), nullable=True))
        batch_op.create_index('ix_jobs_client_status', ['client', 'status'], unique=False)
    op.execute("DELETE FROM artifacts WHERE kind = 'clip'")


def downgrade() -> None:
    with op.batch_alter_table('jobs', schema=None) as batch_op:
        batch_op.drop_index('ix_jobs_client_status')
        batch_op.drop_column('peak_rss_bytes')
        batch_op.drop_column('estimate_json')
        batch_op.drop_column('priority')
        batch_op.drop_column('client')
