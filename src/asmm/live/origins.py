"""Who may drive the live viewer: its own origin and host only, and only the values a user can change.

A web page the user visits in another tab can open a websocket to any address, ``127.0.0.1``
included, and a name that resolves to it (DNS rebinding) can fetch the page; the browser says where
it comes from (``Origin``) and which host it asked for (``Host``).  :class:`OriginPolicy` answers a
request before viser serves it or upgrades it to a websocket:

* ``Host`` must name the viewer: ``localhost``, ``127.0.0.1`` or ``[::1]`` with its port, the address
  it was bound to, and for an address of every interface (``0.0.0.0``, ``::``) this machine's names
  and addresses;
* ``Origin``, when there is one (a browser always sends it with a websocket), must be ``http://``
  one of those hosts, or one allowed on purpose (``allowed_origins``, ``asmm live --allow-origin``).

Anything else gets ``403 Forbidden`` and one log line per origin and host.  A client that is let in
can still only change what the page lets a user change: :func:`user_updates_only` keeps, of a GUI
update message, the ``value`` of a control (a slider moved, a choice made, a button pressed) and
refuses the rest (a control's callbacks, options, labels...), with one log line per client, and a value no
user could give from the page (a choice not among the options, a number outside the slider's range).
"""

from __future__ import annotations

import contextlib
import http
import ipaddress
import logging
import socket
import threading
from urllib.parse import urlsplit

from ..errors import InvalidInputError

__all__ = ["OriginPolicy", "check_origin", "guarded_serving", "user_updates_only", "USER_PROPERTIES", "OneLineErrors"]

log = logging.getLogger("asmm.live")

#: The properties of a GUI control a client may set: what a user changes from the page.
USER_PROPERTIES = frozenset({"value"})

_LOOPBACK_NAMES = ("localhost", "127.0.0.1", "[::1]")
_WILDCARD = ("0.0.0.0", "::", "")
_PATCH_LOCK = threading.Lock()


def check_origin(origin: str) -> str:
    """An origin a user allows on purpose, ``scheme://host[:port]`` (no path), lower-cased.

    Examples
    --------
    >>> check_origin("HTTPS://Example.org:8443")
    'https://example.org:8443'
    """
    if not isinstance(origin, str):
        raise InvalidInputError(f"an allowed origin must be a string such as 'http://host:port', got {origin!r}")
    parts = urlsplit(origin.strip())
    if parts.scheme not in ("http", "https") or not parts.hostname or parts.path not in ("", "/") or parts.query:
        raise InvalidInputError(f"an allowed origin must be 'http://host[:port]' or 'https://host[:port]', got {origin!r}")
    return origin.strip().rstrip("/").lower()


def _bracketed(host: str) -> str:
    try:
        return f"[{host}]" if ipaddress.ip_address(host).version == 6 else host
    except ValueError:
        return host


def _machine_names() -> set:
    """This machine's host names and addresses (for a viewer bound to every interface)."""
    names = {socket.gethostname(), socket.getfqdn()}
    try:
        names |= {info[4][0] for info in socket.getaddrinfo(socket.gethostname(), None)}
    except OSError:
        pass
    return {_bracketed(n.split("%")[0]).lower() for n in names if n}


class OriginPolicy:
    """The hosts and origins the viewer answers (see the module docstring).

    Parameters
    ----------
    host : str
        The address the server is bound to.
    allowed_origins : sequence of str
        Further origins allowed on purpose (:func:`check_origin`).
    """

    def __init__(self, host: str, allowed_origins=()):
        self.host = host
        names = set(_LOOPBACK_NAMES) | {_bracketed(host).lower()}
        if host in _WILDCARD:
            names |= _machine_names()
        self.names = frozenset(names - {""})
        self.allowed_origins = frozenset(check_origin(o) for o in allowed_origins)
        self._logged: set = set()

    def hosts(self, port: int) -> set:
        """The ``Host`` header values answered, for the port bound."""
        return {f"{name}:{port}" for name in self.names} | ({*self.names} if port == 80 else set())

    def refusal(self, headers, port: int) -> str | None:
        """Why a request with these headers is refused, or None when it is answered."""
        host = (headers.get("Host") or "").strip().lower()
        if host not in self.hosts(port):
            return f"host {host or '(none)'!r} is not this viewer's"
        origin = headers.get("Origin")
        if origin is None:
            return None  # not a browser: it could say anything, and the host is right
        origin = origin.strip().rstrip("/").lower()
        if origin in self.allowed_origins or origin in {f"http://{h}" for h in self.hosts(port)}:
            return None
        return f"origin {origin!r} is not this viewer's (asmm live --allow-origin allows one on purpose)"

    def process_request(self, connection, request):
        """A ``process_request`` hook of ``websockets``: 403 for a refused request, None to go on."""
        port = connection.local_address[1] if connection.local_address else 0
        reason = self.refusal(request.headers, port)
        if reason is None:
            return None
        key = (request.headers.get("Origin"), request.headers.get("Host"))
        if key not in self._logged:
            self._logged.add(key)
            log.warning("refused a request to the live viewer: %s", reason)
        return connection.respond(http.HTTPStatus.FORBIDDEN, "Forbidden: this page is served to its own origin only.\n")


@contextlib.contextmanager
def guarded_serving(policy: OriginPolicy):
    """While open, websocket servers started (viser's, in this thread) answer through ``policy`` first."""
    import websockets.asyncio.server as ws_server

    with _PATCH_LOCK:
        serve = ws_server.serve

        def guarded(*args, process_request=None, **kwargs):
            def check(connection, request):
                refused = policy.process_request(connection, request)
                if refused is not None or process_request is None:
                    return refused
                return process_request(connection, request)
            return serve(*args, process_request=check, **kwargs)

        ws_server.serve = guarded
        try:
            yield
        finally:
            ws_server.serve = serve


def user_updates_only(server) -> None:
    """Make the GUI of a ``viser.ViserServer`` take from a client only :data:`USER_PROPERTIES` of its controls."""
    from viser import _messages

    gui = server.gui
    interface = getattr(gui, "_websock_interface", None)
    original = getattr(gui, "_handle_gui_updates", None)
    if interface is None or original is None:
        raise InvalidInputError("this viser version cannot be guarded: install the version asmm[live] names")
    logged = set()

    async def filtered(client_id, message):
        if not isinstance(message.updates, dict):
            log.warning("refused a client's update of a control: expected a mapping of properties, got %s",
                        type(message.updates).__name__)
            return
        updates = message.updates
        refused = sorted(str(k)[:40] for k in updates if k not in USER_PROPERTIES)
        if refused:
            if client_id not in logged:
                logged.add(client_id)
                log.warning("refused a client's change of %s of a control (only its value can be changed)",
                            ", ".join(refused[:5]))
            updates = {k: v for k, v in updates.items() if k in USER_PROPERTIES}
            if not updates:
                return
            message = _messages.GuiUpdateMessage(message.uuid, updates)
        handle = getattr(gui, "_gui_input_handle_from_uuid", {}).get(message.uuid)
        why = None if handle is None or "value" not in updates else _outside(handle, updates["value"])
        if why is not None:
            log.warning("refused a client's value of a control: %s", why)
            return
        await original(client_id, message)

    interface.unregister_handler(_messages.GuiUpdateMessage, original)
    interface.register_handler(_messages.GuiUpdateMessage, filtered)


def _outside(handle, value) -> str | None:
    """Why ``value`` is not one a user could give the control ``handle`` from the page (None if it is)."""
    options = getattr(handle, "options", None)
    if isinstance(options, (tuple, list)) and options and value not in options:
        return f"{_short(value)} is not one of its {len(options)} options"
    low, high = getattr(handle, "min", None), getattr(handle, "max", None)
    current = getattr(handle, "value", None)
    if isinstance(current, (int, float)) and not isinstance(current, bool):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            return f"{_short(value)} is not a number"
        if (low is not None and value < low) or (high is not None and value > high):
            return f"{_short(value)} is outside its range {low} to {high}"
    return None


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:60] + "..."


class OneLineErrors(logging.Filter):
    """On the ``websockets.server`` logger: a client connection that failed on a malformed message is one line.

    ``websockets`` logs the traceback of whatever ended a connection handler ("connection handler
    failed"): for a message that viser could not decode, that is a client's fault, not the server's.
    The record is replaced by one line of the ``asmm.live`` log naming the error; other records pass.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        if record.getMessage() != "connection handler failed" or not record.exc_info:
            return True
        kind, error = record.exc_info[0], record.exc_info[1]
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(error))  # no terminal escapes from a client
        log.warning("closed a client's connection after a malformed message: %s: %s",
                    getattr(kind, "__name__", "error"), text[:200] + ("..." if len(text) > 200 else ""))
        return False
