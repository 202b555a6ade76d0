"""The ``matchlab`` command line (Typer). Every command that prints results accepts ``--json``.

Each command group lives in its own module: its commands are module-level functions, and its
``register(app)`` adds them through :func:`matchlab.cli.output.command`, the one wrapper that turns
the core's errors into ``error: <message>`` and exit code 2. The modules are listed in
``_COMMAND_MODULES``; what a command needs beyond Typer is imported inside it, so
``matchlab --help`` stays fast.
"""

from __future__ import annotations

import importlib

import typer

app = typer.Typer(
    name="matchlab",
    help="A match lab for robot football: team space, concepts and hubs, strategy control.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

# One line per command module; each defines register(app: typer.Typer) -> None.
_COMMAND_MODULES: tuple[str, ...] = (
    "matchlab.cli.matches",
    "matchlab.cli.space",
    "matchlab.cli.jobs",
    "matchlab.cli.hubs",
    "matchlab.cli.game",
    "matchlab.cli.events",
    "matchlab.cli.abstract",
    "matchlab.cli.sim",
    "matchlab.cli.control",
    "matchlab.cli.lab",
    "matchlab.cli.learn",
)


def _register_all() -> None:
    for name in _COMMAND_MODULES:
        importlib.import_module(name).register(app)


def main() -> None:
    _register_all()
    app()
