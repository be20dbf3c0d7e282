"""`handover form serve`: one of a participant's forms on the tablet page, until it is submitted."""
from __future__ import annotations

from pathlib import Path

import typer

from study.console import err_console as err
from study.console import fail

form_app = typer.Typer(name="form", help="The participant's forms as a local web page (the tablet).",
                       no_args_is_help=True)


@form_app.command("serve")
def serve(
    study: Path = typer.Option(..., "--study", help="Study folder (with its design)."),
    participant: str = typer.Option(..., "--participant", help="Participant ID of the design, e.g. P07."),
    form: str = typer.Option(..., "--form",
                             help="consent, demographics or block-N (the questionnaires after block N)."),
    host: str = typer.Option("127.0.0.1", "--host", help="Address to listen on (0.0.0.0: every interface, for a "
                                                          "tablet on the lab's network)."),
    port: int = typer.Option(0, "--port", help="Port (0 picks a free one; give one so a restart keeps the address)."),
) -> None:
    """Serve one form of a participant and exit 0 once a valid submission is stored in their log.

    The first line on stdout is the page's address with its token
    (http://127.0.0.1:PORT/f/TOKEN). Killed and started again, it serves the same form
    at the same token (on the same address when --port is given); a form already stored
    is not served again. The participant's log stays locked while the page is served.
    """
    from protocols.loading import ProtocolError
    from study.design import DesignError
    from study.design_io import read_design
    from study.folder import StudyFolderError, open_study
    from study.forms.app import FormBoard, FormEntry
    from study.forms.forms import FormError, block_of, form_kind
    from study.forms.serve import FormServer, base_url, bind, form_url, lan_address
    from study.forms.steps import block_condition, check_due, open_form, stored
    from study.ids import check_participant_id
    from study.session.state import replay
    from study.store import EventLog, LogDamaged, LogLocked

    try:
        check_participant_id(participant)
        kind = form_kind(form)
        folder = open_study(study)
        if not folder.has_design:
            fail(f"{study}: no design yet; run 'handover design' first")
        design = read_design(folder.root)
        if participant not in design.scheduled_participants():
            fail(f"--participant: {participant} is not in the design of {study}")
        schedule = design.schedule(participant)
        with EventLog.open(folder.root, participant, repair=True) as log:
            state = replay(log.events() if log.path.exists() else [])
            if stored(state, form, folder.loaded.questionnaires):
                err.print(f"{participant}: the {form} form is already stored; nothing to serve")
                return
            check_due(state, form, schedule, participant)
            condition = block_condition(schedule, block_of(form)) if kind == "block" else ""
            sock = bind(host, port)
            request = open_form(log, state, folder, participant, form, condition)
            board = FormBoard()
            for token in request.earlier:
                board.add_stored(token)
            entry = board.add(FormEntry(request.token, request.form, request.store))
            shown = lan_address() or host if host in ("0.0.0.0", "::") else host
            server = FormServer(board, sock, after_store=lambda: setattr(server.server, "should_exit", True))
            typer.echo(form_url(base_url(sock, shown), request.token))
            import sys

            sys.stdout.flush()
            err.print(f"{participant}: serving the {form} form until it is submitted (Ctrl-C stops; the same "
                      "command serves it again)")
            try:
                server.run()
            except KeyboardInterrupt:  # uvicorn stops on Ctrl-C, then passes the signal on
                pass
    except (ProtocolError, StudyFolderError, DesignError, LogDamaged, LogLocked, FormError, OSError,
            ValueError) as e:
        fail(str(e))
    if not entry.stored:
        err.print(f"{participant}: stopped before the {form} form was submitted; nothing of it is stored")
        raise typer.Exit(130)
    err.print(f"{participant}: the {form} form is stored in {log.path}")


def register(app: typer.Typer) -> None:
    """Add this capability's commands to the application."""
    app.add_typer(form_app)
