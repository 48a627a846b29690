"""The guide server inside the operator console (``robias console --listen``).

The socket is bound before the console starts (a bad path or a live server is refused at the
command line, exit 2); the server runs on the console's own event loop, beside the 10 Hz
timer that steps the session, so a guide's command lands on a cycle boundary like a key
press. The console's log says each command from the guide when it is applied (marked
``guide:``, its recorded source) and each answer the guide got (``tour guide: answered ...``);
the operator keeps every key (pause, speed, GoTo, Resume, ``s`` stop...).

Examples
--------
In a test, with the app running under its Pilot::

    guide = ConsoleGuide.bind(tmp_path / "guide.sock")
    app = ListeningConsoleApp(Session(), guide=guide)
    async with app.run_test() as pilot:
        answer = await asyncio.to_thread(GuideClient(guide.path).goto, 2)
"""

from __future__ import annotations

import asyncio
import functools
import inspect
from collections.abc import Callable
from pathlib import Path

from robias_console.guide import endpoint
from robias_console.guide.server import GuideServer
from robias_console.guide.service import GuideService
from robias_console.tui.app import ConsoleApp

LOG_KIND = "console"
"""The message log kind of the lines about the tour guide (they start `tour guide:`)."""


class ConsoleGuide:
    """A bound guide socket waiting for a console to serve it in.

    Use :meth:`bind`; :meth:`start` on the console's loop once it runs, :meth:`close` when it
    ends.
    """

    def __init__(self, path: Path, sock):
        self.path = Path(path)
        self._sock = sock
        self.server: GuideServer | None = None
        self._task: asyncio.Task | None = None

    @classmethod
    def bind(cls, path: Path | None = None) -> ConsoleGuide:
        """Bind the socket at ``path`` (the default path when None); raises EndpointError."""
        path = Path(path) if path is not None else endpoint.default_socket_path()
        return cls(path, endpoint.bind(path))

    def start(self, app: ConsoleApp) -> None:
        """Serve ``app.session`` from now on; say so in the app's log."""
        def note(text: str, time_s: float) -> None:  # after the lines of its cycle
            app.live.note_at(text, time_s, kind=LOG_KIND)

        service = GuideService(app.session, note=note, note_commands=False)
        self.server = GuideServer(service, self._sock, self.path)
        self._task = asyncio.get_running_loop().create_task(self.server.start())
        app.log_view.add(f"tour guide: listening on {self.path}", kind=LOG_KIND)

    def close(self) -> None:
        if self.server is not None:
            self.server.close_now()
        else:
            self._sock.close()
            endpoint.release(self.path, endpoint.identity(self.path))


def _css_of(cls: type) -> list[Path]:
    """``cls.CSS_PATH`` as absolute paths (Textual reads a relative one from the module
    of the class that names it, which would be this one for a subclass)."""
    paths = cls.CSS_PATH if isinstance(cls.CSS_PATH, (list, tuple)) else [cls.CSS_PATH]
    here = Path(inspect.getfile(cls)).parent
    return [here / p for p in paths if p]


class ListeningConsoleApp(ConsoleApp):
    """The operator console serving the tour-guide socket ``guide`` while it runs.

    Textual calls the mount and unmount handlers of every class of the app, so the console's
    own start and end are unchanged; this class only adds the server's.
    """

    CSS_PATH = _css_of(ConsoleApp)

    def __init__(self, session, *, guide: ConsoleGuide, **kwargs):
        if session is None:
            raise ValueError("the tour guide needs a live session (leave out --replay)")
        super().__init__(session, **kwargs)
        self.guide = guide

    def on_mount(self) -> None:
        self.guide.start(self)

    def on_unmount(self) -> None:
        self.guide.close()


def listening_app(session, path: Path | None, fail: Callable[[str], None]):
    """The app class ``robias console --listen`` runs: the console bound to the guide socket
    at ``path`` (default path when None); ``fail`` is told what keeps it from listening."""
    if session is None:
        fail("--listen needs a live session (leave out --replay, or give --map)")
    try:
        guide = ConsoleGuide.bind(path)
    except endpoint.EndpointError as exc:
        fail(str(exc))
        raise  # unreachable: fail() exits
    return functools.partial(ListeningConsoleApp, guide=guide)
