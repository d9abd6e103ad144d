"""The shared key that signs every live message (protocol version 2, docs/live.md).

Both sides sign each STATE and COMMAND with HMAC-SHA256 under one shared key
(:func:`shellguide.live.wire_protocol.sign`); a message with another tag is dropped as ``auth``.
The key is read from a file (``--key-file``) or from the environment variable
:data:`KEY_ENV`: its bytes as they are (a file's trailing newline removed), at least
:data:`MIN_KEY_BYTES` of them. Authentication is on by default: without a key the commands
refuse to start, unless ``--no-auth`` is given, which is accepted on a loopback address only
(the messages are then signed with the empty key: integrity, no authentication).
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Mapping
from pathlib import Path

from shellguide.core.exposure import is_loopback

__all__ = ["KEY_ENV", "MIN_KEY_BYTES", "new_key", "resolve_key"]

#: Environment variable holding the shared key (as text).
KEY_ENV = "SHELLGUIDE_LIVE_KEY"
#: Shortest key accepted (bytes).
MIN_KEY_BYTES = 16


def new_key() -> str:
    """A fresh random key as text (for a simulated robot started by the loop)."""
    return secrets.token_hex(MIN_KEY_BYTES)


def resolve_key(
    key_file: Path | None,
    no_auth: bool,
    host: str,
    environ: Mapping[str, str] | None = None,
) -> bytes:
    """The key for a side bound to or talking to ``host``; ``ValueError`` saying what to do.

    Parameters
    ----------
    key_file
        ``--key-file``: read the key from it (wins over the environment).
    no_auth
        ``--no-auth``: run without a key (loopback only): the empty key.
    host
        The address listened on or connected to.
    environ
        Where :data:`KEY_ENV` is looked up (default: ``os.environ``).
    """
    env = os.environ if environ is None else environ
    if no_auth:
        if key_file is not None:
            raise ValueError("--no-auth and --key-file: give one of them")
        if not is_loopback(host):
            raise ValueError(
                f"--no-auth: {host} is not a loopback address; beyond loopback every message "
                f"must be signed (--key-file FILE or {KEY_ENV})"
            )
        return b""
    if key_file is not None:
        try:
            key = key_file.read_bytes().rstrip(b"\r\n")
        except OSError as exc:
            raise ValueError(f"--key-file {key_file}: cannot read it ({exc.strerror})") from None
        source = f"--key-file {key_file}"
    elif env.get(KEY_ENV):
        key = env[KEY_ENV].encode()
        source = KEY_ENV
    else:
        raise ValueError(
            f"no key to sign messages with: set {KEY_ENV} or give --key-file FILE (the same "
            "key as the robot side; docs/live.md, 'Authentication'), or --no-auth on loopback"
        )
    if len(key) < MIN_KEY_BYTES:
        raise ValueError(
            f"{source}: the key has {len(key)} bytes; at least {MIN_KEY_BYTES} are needed "
            f"(e.g. python -c 'import secrets; print(secrets.token_hex(16))')"
        )
    return key
