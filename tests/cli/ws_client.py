"""A WebSocket client in Python's standard library, enough for the viewer's
feed (waggle view, waggle emulate --view): tests/cli/live_test.py and
tests/net/bridge/emulate_test.py read the live recording with it."""

import base64
import os
import socket
import struct


def ws_messages(host, port, path="/ws", timeout=30):
    """The messages of a WebSocket (RFC 6455, no extensions) until the
    server closes it: [(opcode, bytes)], continuation frames joined."""
    s = socket.create_connection((host, port), timeout=timeout)
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall(("GET %s HTTP/1.1\r\nHost: %s:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n\r\n" % (path, host, port, key)).encode())
    buf = b""
    while b"\r\n\r\n" not in buf:
        chunk = s.recv(4096)
        if not chunk:
            raise RuntimeError("the server closed the connection during the handshake")
        buf += chunk
    head, buf = buf.split(b"\r\n\r\n", 1)
    if b" 101 " not in head.split(b"\r\n")[0]:
        raise RuntimeError("no WebSocket upgrade: " + head.decode(errors="replace"))

    def need(n):
        nonlocal buf
        while len(buf) < n:
            chunk = s.recv(65536)
            if not chunk:
                raise EOFError
            buf += chunk
        out, buf = buf[:n], buf[n:]
        return out

    messages, op, data = [], None, b""
    try:
        while True:
            b0, b1 = need(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", need(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", need(8))[0]
            payload = need(n)
            opcode = b0 & 0x0F
            if opcode == 8:  # close
                break
            if opcode in (1, 2):
                op, data = opcode, payload
            elif opcode == 0:
                data += payload
            else:
                continue  # ping/pong
            if b0 & 0x80:
                messages.append((op, data))
    except EOFError:
        pass
    s.close()
    return messages
