"""The tablet page: a FastAPI app over a board of forms, each at `/f/<token>`.

The app holds no study logic: each `FormEntry` brings its `Form`, its token and a
`store` callback (which appends to the participant's log and returns once the append is
fsynced). Rules the page enforces, whatever the client sends:

- an unknown token is 404; a form already stored is 409 on POST (nothing stored) and
  the "already submitted" page on GET;
- a body must be `application/x-www-form-urlencoded` UTF-8 of at most 64 KiB (415, 413,
  400 otherwise), parsed in memory: no request body ever reaches a file or a log;
- a missing, unknown, repeated or out-of-range answer is 422 with the page shown again,
  the message next to the item and every entry kept;
- a valid submission is stored (under one lock, so two at once cannot both be) before
  the thank-you response is sent.
"""
from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Callable
from urllib.parse import parse_qsl

from fastapi import FastAPI, Request
from fastapi.responses import HTMLResponse, Response
from jinja2 import Environment, PackageLoader, select_autoescape
from starlette.background import BackgroundTask
from starlette.exceptions import HTTPException as StarletteHTTPException

from study.forms.forms import Checked, Form, validate

logger = logging.getLogger(__name__)

MAX_BODY_BYTES = 64 * 1024
MAX_FIELDS = 400
REFRESH_S = 4  # the thank-you page looks again for the next form this often (no JavaScript needed)
HEADERS = {
    "Cache-Control": "no-store",  # answers and tokens stay off the tablet's disk cache
    "Referrer-Policy": "no-referrer",  # the token never leaves in a Referer header
    "X-Frame-Options": "DENY",
    "X-Content-Type-Options": "nosniff",
    "Content-Security-Policy": "default-src 'none'; style-src 'self'; script-src 'self'; img-src 'self'; "
                               "form-action 'self'; frame-ancestors 'none'; base-uri 'none'",
}
STATIC = {"forms.css": "text/css; charset=utf-8", "forms.js": "text/javascript; charset=utf-8"}


@dataclass
class FormEntry:
    """One form on the board. `form` is None for an earlier form known only by its token (stored)."""

    token: str
    form: Form | None
    store: Callable[[dict[str, Any]], str] | None = None
    stored: bool = False
    thanks: str = ""
    done: threading.Event = field(default_factory=threading.Event)


class FormBoard:
    """The forms a server knows, by token; the one open form is where finished pages lead next."""

    def __init__(self) -> None:
        self._entries: dict[str, FormEntry] = {}
        self._lock = threading.Lock()  # one submission at a time: a form is stored at most once

    def add(self, entry: FormEntry) -> FormEntry:
        with self._lock:
            old = self._entries.get(entry.token)
            if old is not None and old.stored:
                return old
            self._entries[entry.token] = entry
            return entry

    def add_stored(self, token: str) -> None:
        """A form of an earlier run, already stored: its address shows the "already submitted" page."""
        with self._lock:
            self._entries.setdefault(token, FormEntry(token, None, stored=True))

    def get(self, token: str) -> FormEntry | None:
        return self._entries.get(token)

    def open_entry(self) -> FormEntry | None:
        """The form waiting to be filled, if any (newest first)."""
        for e in reversed(list(self._entries.values())):
            if not e.stored and e.form is not None:
                return e
        return None

    def submit(self, entry: FormEntry, pairs: list[tuple[str, str]]) -> tuple[int, Checked | None]:
        """(200, checked) stored; (409, None) already stored; (422, checked) refused."""
        with self._lock:
            if entry.stored:
                return 409, None
            checked = validate(entry.form, pairs)
            if not checked.ok:
                return 422, checked
            entry.thanks = entry.store(checked.values)  # appended and fsynced, or it raises
            entry.stored = True
        entry.done.set()
        return 200, checked


def _templates() -> Environment:
    env = Environment(loader=PackageLoader("study.forms", "templates"), autoescape=select_autoescape(["html"]),
                      trim_blocks=True, lstrip_blocks=True)
    return env


class _BadBody(Exception):
    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status, self.message = status, message


async def _read_pairs(request: Request) -> list[tuple[str, str]]:
    """The urlencoded pairs of the body, in memory; _BadBody with the status for anything else."""
    ctype = request.headers.get("content-type", "")
    mime, _, params = ctype.partition(";")
    if mime.strip().lower() != "application/x-www-form-urlencoded":
        raise _BadBody(415, "send the form as application/x-www-form-urlencoded")
    for p in params.split(";"):
        k, _, v = p.partition("=")
        if k.strip().lower() == "charset" and v.strip().strip('"').lower() not in ("utf-8", "utf8"):
            raise _BadBody(415, "the form must be sent as UTF-8")
    declared = request.headers.get("content-length")
    if declared is not None and (not declared.isdigit() or int(declared) > MAX_BODY_BYTES):
        raise _BadBody(413, f"the form may be at most {MAX_BODY_BYTES} bytes")
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > MAX_BODY_BYTES:
            raise _BadBody(413, f"the form may be at most {MAX_BODY_BYTES} bytes")
    try:
        text = bytes(body).decode("ascii")
        return parse_qsl(text, keep_blank_values=True, strict_parsing=False, encoding="utf-8", errors="strict",
                         max_num_fields=MAX_FIELDS)
    except (UnicodeDecodeError, ValueError):
        raise _BadBody(400, "the form's encoding could not be read") from None


def create_app(board: FormBoard, *, title: str = "Handover study") -> FastAPI:
    """The page's app for the forms on `board` (add forms to the board at any time)."""
    app = FastAPI(title=title, docs_url=None, redoc_url=None, openapi_url=None)
    env = _templates()

    def page(template: str, status: int, **context: Any) -> HTMLResponse:
        html = env.get_template(template).render(site=title, **context)
        return HTMLResponse(html, status_code=status, headers=HEADERS)

    def message(status: int, heading: str, text: str) -> HTMLResponse:
        return page("message.html", status, heading=heading, text=text, refresh=None)

    def submitted(entry: FormEntry, status: int, thanks: str | None = None,
                  background: BackgroundTask | None = None) -> HTMLResponse:
        r = page("submitted.html", status, thanks=thanks or entry.thanks, again=thanks is None, refresh=REFRESH_S,
                 refresh_url=f"/f/{entry.token}")
        r.background = background
        return r

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException) -> Response:
        if exc.status_code == 404:
            return message(404, "Not found", "There is no form at this address. Ask the experimenter for the "
                                             "address shown at the terminal.")
        if exc.status_code == 405:
            r = message(405, "Not allowed", "Open the address in the browser and use the form's button.")
            r.headers["Allow"] = "GET, HEAD, POST"
            return r
        return message(exc.status_code, "Request refused", str(exc.detail))

    @app.get("/static/{name}")
    def static(name: str) -> Response:
        if name not in STATIC:
            raise StarletteHTTPException(404)
        data = resources.files("study.forms").joinpath("static", name).read_bytes()
        return Response(data, media_type=STATIC[name], headers={"Cache-Control": "max-age=3600",
                                                                  "X-Content-Type-Options": "nosniff"})

    @app.get("/f/{token}")
    def show(token: str) -> Response:
        entry = board.get(token)
        if entry is None:
            raise StarletteHTTPException(404)
        if entry.stored:
            nxt = board.open_entry()
            if nxt is not None and nxt.token != token:
                return Response(status_code=303, headers={**HEADERS, "Location": f"/f/{nxt.token}"})
            return submitted(entry, 200, None)
        return page("form.html", 200, form=entry.form, errors={}, general=(), entered={}, token=token)

    @app.post("/f/{token}")
    async def submit(token: str, request: Request) -> Response:
        entry = board.get(token)
        if entry is None:
            raise StarletteHTTPException(404)
        if entry.stored:
            return submitted(entry, 409, None)
        try:
            pairs = await _read_pairs(request)
        except _BadBody as exc:
            return message(exc.status, "Request refused", exc.message)
        try:
            status, checked = board.submit(entry, pairs)
        except Exception:  # the store failed (disk full, log damaged): nothing was stored, say so
            logger.exception("form %s of %s: storing the answers failed", entry.form.name, entry.form.participant)
            return message(503, "Not saved", "Your answers could not be saved. Please tell the experimenter.")
        if status == 409:
            return submitted(entry, 409, None)
        if status == 422:
            n = len(checked.errors)
            return page("form.html", 422, form=entry.form, errors=checked.errors, general=checked.general,
                        entered=checked.entered, token=token, n_errors=n)
        logger.info("form %s of %s stored", entry.form.name, entry.form.participant)
        after = getattr(request.app.state, "after_store", None)  # runs once the response is sent
        return submitted(entry, 200, entry.thanks, background=BackgroundTask(after) if after else None)

    return app
