"""Start the studio's server (uvicorn) on a socket bound before the page is announced."""

from __future__ import annotations

import signal
import socket
import threading
import webbrowser
from typing import Callable, Sequence

from pcprint.errors import SpecError, require

__lazy_modules__ = ["pcprint.studio.server"]
import pcprint.studio.server as studio_server


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on ``host:port`` (port 0: any free one). Bound here, not by
    uvicorn, so the address printed (and opened) is the one listening, port 0 included."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise SpecError(f"cannot listen on {host}:{port}: {exc.strerror or exc}", file="--port",
                        expected="a free port (or --port 0 for any)") from None
    sock.listen(128)
    return sock


def make_server(*, sock: socket.socket, host: str, designs_dir: str, initial: str | None = None,
                preset_dirs: Sequence[str] = (), warm: bool = False):
    """The uvicorn server for the app on ``sock`` (run it with ``server.run(sockets=[sock])``).
    ``warm``: load the modules and answer the page's first requests in a thread of their own
    now (:func:`pcprint.studio.server.warm_up`): ``sock`` already listens, so a page that
    connects meanwhile waits in its queue, and the server's start waits for none of it."""
    uvicorn = require("uvicorn", "uvicorn", "studio", "pcprint studio")
    port = sock.getsockname()[1]
    studio = studio_server.Studio(designs_dir=designs_dir, initial=initial, preset_dirs=preset_dirs)
    state = {"initial": True} if initial is not None else {"preset": "5layer"}
    app = studio_server.create_app(studio, host=host, port=port, initial_state=state)
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off")
    server = uvicorn.Server(config)

    def stop(sig: int, frame) -> None:
        # uvicorn's own handler records the signal and raises it again once shut down (the
        # command would then report "interrupted"); Ctrl-C or SIGTERM is how the studio is
        # stopped: shut down and end normally. A second Ctrl-C stops without waiting.
        if server.should_exit and sig == signal.SIGINT:
            server.force_exit = True
        server.should_exit = True

    server.handle_exit = stop
    if warm:
        threading.Thread(target=studio_server.warm_up, args=(studio, state), name="pcprint-studio-warm-up",
                         daemon=True).start()
    return server


def url(host: str, port: int) -> str:
    name = f"[{host}]" if ":" in host else host
    if host in ("0.0.0.0", "::"):
        name = "127.0.0.1"
    return f"http://{name}:{port}/"


def serve(*, host: str, port: int, designs_dir: str, initial: str | None, preset_dirs: Sequence[str],
          open_browser: bool, say: Callable[[str], None]) -> None:
    sock = bind(host, port)
    server = make_server(sock=sock, host=host, designs_dir=designs_dir, initial=initial, preset_dirs=preset_dirs,
                         warm=True)
    address = url(host, sock.getsockname()[1])
    say(f"pcprint studio: {address} (designs in {designs_dir}; Ctrl-C stops it)")
    if open_browser:
        webbrowser.open(address)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
    say("pcprint studio: stopped")
