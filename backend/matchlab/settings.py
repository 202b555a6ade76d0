"""Settings, validated once at start-up (pydantic-settings). Environment prefix ``MATCHLAB_``.

``DATABASE_URL`` (no prefix, the usual name) selects the database; by default a SQLite file in
the data directory. Services bind 127.0.0.1 unless ``MATCHLAB_HOST`` says otherwise.
"""

from __future__ import annotations

import os
import secrets
from functools import lru_cache
from pathlib import Path

from pydantic import AliasChoices, Field, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="MATCHLAB_", extra="ignore")

    data_dir: Path = Path("var")
    database_url: str = Field(
        default="", validation_alias=AliasChoices("DATABASE_URL", "MATCHLAB_DATABASE_URL")
    )
    host: str = "127.0.0.1"
    port: int = 8000
    viewer_host: str = "127.0.0.1"
    viewer_port: int = 8080
    # Token for endpoints that delete data or move robots; generated into data_dir/token if unset.
    token: str = ""
    # Uploads, job launches and live-channel changes need the token too when the service is
    # reachable beyond loopback; set this to require it on loopback as well (behind a proxy).
    token_always: bool = False
    # Host names the service answers to (DNS rebinding): comma-separated, "*" for any; empty =
    # loopback names plus the bind address (and this machine's names when bound to all).
    allowed_hosts: str = ""
    # Origins besides the service's own whose pages may send changes (comma-separated).
    allowed_origins: str = ""
    max_upload_bytes: int = 64 * 1024 * 1024
    # Any other request body (job parameters, replay requests...).
    max_body_bytes: int = 1024 * 1024
    # Decompressed matches kept in memory for the API and the viewer (a full RoboCup match is
    # ~26 MB of arrays; a miss costs ~60 ms of decompression).
    match_cache_size: int = 16
    # Positions only (~3 MB a RoboCup match), for the frames and cells a viewer scrubs through:
    # many more matches than the full cache, each loaded in a tenth of the time.
    position_cache_size: int = 96
    # Requests that name matches: at most this many ids (duplicates count once).
    max_ids_per_request: int = 200
    # Open event streams (SSE) and WebSockets, per client address and in all: each costs the
    # event loop a wake-up per frame or per poll; past these a new one is refused (429 / 1013).
    max_streams_per_client: int = Field(16, ge=1)
    max_streams: int = Field(64, ge=1)
    # What an uploaded or imported log may hold (matchlab.io.limits.ReadLimits takes its defaults
    # from here; README "Settings"). A full RoboCup game is ~7 500 frames, 25 MB of text, 4-5x
    # its gzip, with a 4 KB server_param line and ~22 KB of metadata; a 60 Hz robot tracking log
    # of a 13-minute match is 47 000 frames.
    max_inflate_ratio: float = 20.0  # inflated size / gzip size
    max_inflated_bytes: int = 256 << 20  # inflated size, whatever the ratio
    max_frames: int = 50_000
    max_players_per_team: int = 11  # the largest team of the leagues we read (11 a side)
    max_line_bytes: int = 64 << 10  # longest line, header and metadata lines included
    max_meta_bytes: int = 256 << 10  # metadata kept with the match (header, messages, # lines)
    # Uploads are read in child processes (matchlab.io.isolated): how many at once, and each
    # one's address-space cap and wall-clock limit.
    parse_workers: int = 2
    parse_memory_bytes: int = 3 << 30
    parse_time_limit_s: float = 60.0
    workers: int = Field(default_factory=lambda: max(1, (os.cpu_count() or 2) - 1))
    # Job workers run this much nicer than the service (os.nice): an hour of mining or an
    # export yields the CPU to the requests people are waiting on; 0 keeps the same priority.
    worker_nice: int = Field(10, ge=0, le=19)
    dask_address: str = ""
    # Job queue: empty = huey on a SQLite file in data_dir (one machine); redis://... for many.
    queue_url: str = ""
    # Extra modules that register job kinds (comma-separated import paths).
    job_modules: str = ""
    # How long a writer waits for SQLite's write lock before "database is locked" (every write
    # transaction is short, so waits are milliseconds; store/db.py).
    db_busy_timeout_s: float = 30.0
    # A running job whose heartbeat is older than this is presumed lost and retried.
    job_stale_after_s: float = 15.0
    # What one job may cost (matchlab.jobs.kinds.Cost): a job whose estimate is over either is
    # refused with a 422 naming the parameters, and its process runs under an address-space
    # limit of job_memory_bytes, so a wrong estimate fails the job, never the machine. Sized
    # for 2 cores and 24 GB: one worker at 4 GB beside the service and two upload readers at
    # 3 GB each; two hours of one core at most. Its time limit is a few times its estimate.
    job_memory_bytes: int = Field(4 << 30, ge=256 << 20)
    job_max_seconds: float = Field(2 * 3600.0, gt=0)
    # Jobs queued or running at once per client: the owner (the admin token, the CLI) and each
    # anonymous loopback client (a browser or script without the token). The owner's jobs are
    # taken from the queue first.
    job_quota_owner: int = Field(50, ge=1)
    job_quota_anonymous: int = Field(4, ge=0)

    @field_validator("database_url")
    @classmethod
    def _normalise_url(cls, v: str) -> str:
        # Heroku-style URLs and bare psycopg names map to SQLAlchemy's psycopg 3 driver.
        if v.startswith("postgres://"):
            v = "postgresql://" + v[len("postgres://"):]
        if v.startswith("postgresql://"):
            v = "postgresql+psycopg://" + v[len("postgresql://"):]
        return v

    @property
    def resolved_database_url(self) -> str:
        if self.database_url:
            return self.database_url
        return _sqlite_url(self.data_dir, os.getcwd())  # asked on every request: resolving costs syscalls

    def ensure_dirs(self) -> None:
        self.data_dir.mkdir(parents=True, exist_ok=True)

    def resolved_token(self) -> str:
        """The admin token: the configured one, or one generated once into data_dir/token."""
        if self.token:
            return self.token
        self.ensure_dirs()
        path = self.data_dir / "token"
        if path.exists():
            return path.read_text().strip()
        token = secrets.token_urlsafe(24)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as fh:
            fh.write(token + "\n")
        return token


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    return Settings()


@lru_cache(maxsize=64)
def _sqlite_url(data_dir: Path, cwd: str) -> str:
    return f"sqlite:///{(Path(cwd) / data_dir / 'matchlab.sqlite').resolve()}"
