"""The `handover` console script: assembles the command groups of each capability."""
from __future__ import annotations

import typer

from study.commands import analysis, delivery, grasp, intent, paper
from study.commands import study as study_commands
from study.commands import session as session_commands
from study.commands import store as store_commands
from study.commands import export as export_commands
from study.commands import form as form_commands
from study.commands import objective as objective_commands

app = typer.Typer(
    name="handover",
    help=(
        "handover-study: run, simulate and analyse robot-to-human handover user studies "
        "(UR5e + Robotiq 2F-85, intent-aware grasping, MDMT trust, safety and comfort)."
    ),
    no_args_is_help=True,
    rich_markup_mode="rich",
    pretty_exceptions_show_locals=False,
)


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import version

        typer.echo(f"handover-study {version('handover-study')}")
        raise typer.Exit()


@app.callback()
def _root(
    show_version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Show the version and exit."
    ),
    verbose: int = typer.Option(
        0, "--verbose", "-v", count=True, help="Log what the pipeline and the devices do to stderr (-vv: debug)."
    ),
) -> None:
    """Run, simulate and analyse robot-to-human handover user studies."""
    if verbose:
        import logging

        from rich.logging import RichHandler

        from study.console import err_console

        logging.basicConfig(level=logging.DEBUG if verbose > 1 else logging.INFO, format="%(name)s: %(message)s",
                            handlers=[RichHandler(console=err_console, show_path=False)], force=True)


for _module in (study_commands, session_commands, store_commands, export_commands, analysis, paper, grasp, delivery, intent,
                form_commands):
    _module.register(app)
objective_commands.register(app)


def main() -> None:
    """Entry point of the console script."""
    app()


if __name__ == "__main__":
    main()
