"""The explorer's guard on the wire: what it accepts from a client, and how it answers one.

The explorer listens on this machine only by default, yet a web page in the user's browser can
reach it; so every request is checked before it reaches the run: a body is at most
:data:`MAX_BODY` bytes of JSON sent as ``application/json`` (:func:`parse_body`), the ``Host``
header must be one of the names the server was started for (:func:`allowed_hosts_for`, a guard
against DNS rebinding), and every answer carries :data:`SECURITY_HEADERS` (no script, frame or
resource from elsewhere). Anything the client got wrong is a :class:`ClientError` with its 4xx
status; answers are strict JSON (:func:`dumps`: NaN as ``null``).
"""

import ipaddress
import json
import socket
from collections.abc import Sequence
from typing import Any

from ..errors import SammError
from ..io.jsonio import dumps_bytes

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "MAX_BODY", "SECURITY_HEADERS", "ClientError",
           "allowed_hosts_for", "dumps", "invalid", "is_loopback", "parse_body"]

DEFAULT_HOST = "127.0.0.1"
"""The address ``samm explore`` listens on unless told: this machine only."""
DEFAULT_PORT = 8765
"""The port ``samm explore`` listens on unless told."""

MAX_BODY = 1 << 20
"""The largest request body the explorer reads, in bytes."""
_LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
SECURITY_HEADERS = {
    "Content-Security-Policy": ("default-src 'self'; img-src 'self' data: blob:;"
                                " style-src 'self'; script-src 'self'; connect-src 'self';"
                                " object-src 'none'; base-uri 'none'; frame-ancestors 'none'"),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}
"""The headers of every answer: a strict content security policy, no sniffing, no referrer."""


class ClientError(SammError):
    """A request the explorer cannot answer: bad input (4xx), with a message for the user.

    Parameters
    ----------
    status : int
        The HTTP status (400 malformed, 404 no such thing, 413 too large, 422 invalid value).
    message : str
    """

    def __init__(self, status: int, message: str):
        self.status = status
        self.message = message
        super().__init__(message)


def invalid(message: str) -> ClientError:
    """A ClientError 422: the request is well formed, a value in it is not."""
    return ClientError(422, message)


def dumps(obj: Any) -> bytes:
    """Compact strict JSON of ``obj`` (:func:`samm.io.jsonio.dumps`: NaN as null), as UTF-8."""
    return dumps_bytes(obj, compact=True)


def parse_body(raw: bytes, content_type: str | None = None) -> dict:
    """The JSON object of a request body (ClientError 400/413/415 when it is not one).

    A body that is not empty must be sent as ``application/json`` (``content_type``, the
    request's Content-Type header; None: not checked); else 415.
    """
    if len(raw) > MAX_BODY:
        raise ClientError(413, f"request body is larger than {MAX_BODY} bytes")
    if not raw.strip():
        return {}
    if content_type is not None:
        media = content_type.split(";", 1)[0].strip().lower()
        if media != "application/json":
            raise ClientError(415, f"request body must be application/json, got Content-Type"
                                   f" {content_type[:100]!r}")
    try:
        body = json.loads(raw.decode("utf-8"))  # JSON on the wire is UTF-8 (RFC 8259)
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ClientError(400, f"request body is not valid JSON: {exc}") from None
    if not isinstance(body, dict):
        raise invalid(f"request body must be a JSON object, got {type(body).__name__}")
    return body


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) is this machine's loopback."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def allowed_hosts_for(host: str, extra: Sequence[str] = ()) -> list[str]:
    """The Host names the explorer answers to when it listens on ``host``.

    Always the loopback names and ``host`` itself (so that the printed URL works, e.g. on
    127.0.0.2); on a non-loopback address also this machine's name and fully qualified name
    and its addresses; then ``extra`` (``samm explore --allow-host``; ``"*"``: any host, no
    check).
    """
    names = [*_LOOPBACK_NAMES, "[::1]"]
    if host not in ("0.0.0.0", "::", ""):
        names.append(host.strip("[]"))
    if not is_loopback(host):
        try:
            me = socket.gethostname()
            names += [me, socket.getfqdn()]
            names += socket.gethostbyname_ex(me)[2]
        except OSError:
            pass
    names += [str(h) for h in extra]
    return list(dict.fromkeys(n for n in names if n))

