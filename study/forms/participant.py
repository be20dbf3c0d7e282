"""The participant on the tablet: the session's forms on the page, everything else at the terminal.

`WebParticipant` is a `FormFiller` (study.session.actors): the runner hands it consent,
demographics and each block's questionnaires as whole forms; it puts each on one page
server that lives as long as the session and waits until the page has stored a valid
submission. Requests and clarification answers still come from the terminal
participant it wraps (typed or spoken). The first form's address is shown at the
terminal with a QR code; a submitted page looks again every few seconds and opens the
next form by itself, so the tablet needs the address once.
"""
from __future__ import annotations

import logging
import socket
from typing import Any, Callable, Sequence

from study.forms.app import FormBoard, FormEntry
from study.forms.serve import LOCALHOST, FormServer, base_url, bind, form_url, lan_address, print_qr
from study.session.actors import FormRequest, TrialContext

logger = logging.getLogger(__name__)


class WebParticipant:
    """Forms on the tablet page at host:port (127.0.0.1 and a free port unless given); `close()` stops it.

    `terminal` answers the trial prompts (a `TerminalParticipant`); `show(text)` writes to
    the experimenter's screen (default: the terminal's console); `qr=False` leaves the QR
    code out (tests)."""

    def __init__(self, terminal: Any, *, host: str = LOCALHOST, port: int = 0,
                 show: Callable[[str], None] | None = None, qr: bool = True, poll_s: float = 0.5):
        self.terminal = terminal
        self.host, self.port = host, port
        self._show = show or (lambda text: terminal.term.console.print(text, markup=False, highlight=False))
        self._qr = qr
        self._poll_s = poll_s
        self.board = FormBoard()
        self._server: FormServer | None = None
        self._sock: socket.socket | None = None
        self.base = ""
        self.opened: list[str] = []  # addresses shown, in order

    # the trial side is the terminal's
    @property
    def receiving_hand(self):
        return self.terminal.receiving_hand

    @receiving_hand.setter
    def receiving_hand(self, hand) -> None:
        self.terminal.receiving_hand = hand

    def request(self, ctx: TrialContext):
        return self.terminal.request(ctx)

    def answer(self, ctx: TrialContext, question: str, candidates: tuple[str, ...]):
        return self.terminal.answer(ctx, question, candidates)

    def consent(self, text: str, statements: Sequence[str]) -> bool:  # pragma: no cover - the runner calls fill
        raise TypeError("WebParticipant answers whole forms: the runner calls fill()")

    def demographics(self, fields: Sequence[Any]) -> dict[str, Any]:  # pragma: no cover
        raise TypeError("WebParticipant answers whole forms: the runner calls fill()")

    def rate(self, block, questionnaire, item_ids, block_results):  # pragma: no cover
        raise TypeError("WebParticipant answers whole forms: the runner calls fill()")

    # the forms
    def start(self) -> str:
        """Bind and start the page server (once); returns its base address."""
        if self._server is None:
            self._sock = bind(self.host, self.port)
            shown = self.host
            if self.host in ("0.0.0.0", "::"):
                shown = lan_address() or self.host
            self.base = base_url(self._sock, shown)
            self._server = FormServer(self.board, self._sock).start()
        return self.base

    def fill(self, request: FormRequest) -> None:
        """Serve `request.form` until the page has stored a valid submission."""
        first = self._server is None
        self.start()
        for token in request.earlier:
            self.board.add_stored(token)
        entry = self.board.add(FormEntry(request.token, request.form, request.store))
        url = form_url(self.base, request.token)
        self.opened.append(url)
        self._show(f"{request.form.title}: waiting for the participant on the tablet at {url}")
        if first and self._qr:
            print_qr(url, self._show)
            self._show("(scan it with the tablet; the page moves on to each next form by itself)")
        while not entry.done.wait(self._poll_s):
            pass
        self._show(f"{request.form.title}: stored")

    def close(self) -> None:
        if self._server is not None:
            self._server.stop()
            self._server = None
