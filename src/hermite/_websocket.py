"""The little of RFC 6455 (WebSocket) the explainer needs: the handshake key and frames.

The page sends its drag updates over one WebSocket instead of one ``fetch`` each: on this
project's 2-core machine a round trip through Chromium's ``fetch`` costs about 4 ms before the
server does anything, a WebSocket message about 0.4 ms. Messages are text (JSON), from the
page masked as the protocol requires, to it unmasked; continuation frames are joined, pings
answered, and anything larger than the caller's limit refused.
"""

from __future__ import annotations

import base64
import hashlib
import struct
from io import BufferedIOBase

__all__ = ["BINARY", "CLOSE", "PING", "PONG", "TEXT", "FrameError", "accept_key", "read_message",
           "write_frame"]  # fmt: skip

CONTINUATION, TEXT, BINARY, CLOSE, PING, PONG = 0x0, 0x1, 0x2, 0x8, 0x9, 0xA
_GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11"  # fixed by the RFC


class FrameError(ValueError):
    """A frame the protocol forbids, or a message over the size limit; ``code`` to close with."""

    def __init__(self, message: str, code: int = 1002) -> None:
        super().__init__(message)
        self.code = code


def accept_key(key: str) -> str:
    """``Sec-WebSocket-Accept`` for the client's ``Sec-WebSocket-Key``.

    Examples
    --------
    >>> accept_key("dGhlIHNhbXBsZSBub25jZQ==")  # the RFC's own example
    's3pPLMBiTxaQ9kYGzzhZRbK+xOo='
    """
    return base64.b64encode(hashlib.sha1((key + _GUID).encode()).digest()).decode()


def _read_exactly(stream: BufferedIOBase, size: int) -> bytes:
    data = stream.read(size)
    if len(data) != size:
        raise EOFError("the connection closed inside a frame")
    return data


def _read_frame(stream: BufferedIOBase, limit: int) -> tuple[bool, int, bytes]:
    first, second = _read_exactly(stream, 2)
    final, opcode = bool(first & 0x80), first & 0x0F
    if first & 0x70:
        raise FrameError("reserved bits set: no extension was agreed")
    if not second & 0x80:
        raise FrameError("frames from the page must be masked")
    size = second & 0x7F
    if size == 126:
        size = struct.unpack(">H", _read_exactly(stream, 2))[0]
    elif size == 127:
        size = struct.unpack(">Q", _read_exactly(stream, 8))[0]
    if size > limit:
        raise FrameError(f"a message of {size} bytes is over the limit of {limit}", 1009)
    mask = _read_exactly(stream, 4)
    masked = _read_exactly(stream, size)
    # XOR with the repeated 4-byte mask, as one big integer (a Python loop costs ~0.1 us a byte)
    key = (mask * (size // 4 + 1))[:size]
    payload = (int.from_bytes(masked, "big") ^ int.from_bytes(key, "big")).to_bytes(size, "big")
    return final, opcode, payload


def read_message(stream: BufferedIOBase, reply: BufferedIOBase, limit: int) -> tuple[int, bytes]:
    """The next data or close message: ``(opcode, payload)``; pings are answered on ``reply``.

    Raises
    ------
    FrameError
        For frames the protocol forbids, or a message over ``limit`` bytes.
    EOFError
        If the connection closes mid-frame.
    """
    parts: list[bytes] = []
    opcode = None
    while True:
        final, kind, payload = _read_frame(stream, limit)
        if kind >= CLOSE:  # control frames come whole, even between a message's fragments
            if not final or len(payload) > 125:
                raise FrameError("control frames must be whole and at most 125 bytes")
            if kind == PING:
                write_frame(reply, PONG, payload)
                continue
            if kind == PONG:
                continue
            return CLOSE, payload
        if (kind == CONTINUATION) != (opcode is not None):
            raise FrameError("a continuation frame must follow an unfinished message")
        if opcode is None:
            opcode = kind
        parts.append(payload)
        if sum(map(len, parts)) > limit:
            raise FrameError(f"a message over the limit of {limit} bytes", 1009)
        if final:
            return opcode, b"".join(parts)


def write_frame(stream: BufferedIOBase, opcode: int, payload: bytes) -> None:
    """Write one whole unmasked frame, header and payload in a single write."""
    size = len(payload)
    if size < 126:
        header = struct.pack(">BB", 0x80 | opcode, size)
    elif size < 1 << 16:
        header = struct.pack(">BBH", 0x80 | opcode, 126, size)
    else:
        header = struct.pack(">BBQ", 0x80 | opcode, 127, size)
    stream.write(header + payload)
    stream.flush()
