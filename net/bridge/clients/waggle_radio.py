"""A client of waggle's emulated radio (`waggle emulate`), standard library only.

An external program joins the radio as a node, reports where it is, sends
frames and receives what the channel delivers to it. The datagrams are those
of net/bridge/protocol.h (version 1); the paper's 6-byte belief packet is
encode_packet / decode_packet (robots/message.h).

    from waggle_radio import Node, encode_packet, decode_packet, HAS_BLOCK
    node = Node(("127.0.0.1", 47800), x=12.0, y=6.0)   # joins; node.id is its id
    stamp, refused = node.send(encode_packet(60, 30, HAS_BLOCK, 7, 1.0))
    for f in node.receive(timeout=1.0):                 # frames delivered meanwhile
        print(f.sender, f.arrived_ns, decode_packet(f.data))
    node.move(12.5, 6.0)
    node.close()                                        # BYE
"""

import math
import socket
import struct
import time
from collections import namedtuple

VERSION = 1
ANY_NODE = 0xFFFFFFFF
MAX_FRAME = 32

HELLO, MOVE, SEND, BYE = 1, 2, 3, 4
WELCOME, SENT, FRAME, ERROR = 129, 130, 131, 132

ERRORS = {1: "bad_magic", 2: "bad_version", 3: "short", 4: "long", 5: "unknown_type",
          6: "unknown_node", 7: "id_taken", 8: "bad_position", 9: "full"}

# The paper's cell states.
UNKNOWN, EMPTY, HAS_BLOCK = 1, 2, 3

# A delivered frame: its simulated arrival time, the node that sent it, whether
# the channel corrupted it, its bytes, and when this client read it
# (time.monotonic()).
Frame = namedtuple("Frame", "arrived_ns sender corrupted data read_at")


class RadioError(Exception):
    """The emulator refused a datagram: .code (see ERRORS) and its message."""

    def __init__(self, code, message):
        super().__init__("%s: %s" % (ERRORS.get(code, code), message))
        self.code = code
        self.name = ERRORS.get(code, str(code))


def header(kind, node):
    return b"WG" + struct.pack("<BBI", VERSION, kind, node)


def pheromone_byte(tau):
    """round(255 tau) rounded half away from zero, as the robots' codec does (C's
    lround; Python's round() rounds half to even); 0 for tau <= 0 or NaN, 255 for
    tau >= 1. tests/robots/packet_vectors.csv holds both codecs to this."""
    if not tau > 0.0:
        return 0
    if tau >= 1.0:
        return 255
    v = tau * 255.0
    whole = math.floor(v)
    return int(whole) + (1 if v - whole >= 0.5 else 0)


def encode_packet(x, y, state, entity, tau):
    """The 6-byte packet: cell (x, y), state, block id, pheromone byte (pheromone_byte)."""
    return bytes([x, y, state, 0, entity, pheromone_byte(tau)])


def decode_packet(data):
    """(x, y, state, entity, tau) of a 6-byte packet, or None if it is malformed."""
    if len(data) != 6 or data[3] != 0 or data[2] not in (UNKNOWN, EMPTY, HAS_BLOCK):
        return None
    return data[0], data[1], data[2], data[4], data[5] / 255.0


class Node:
    """One external node on the emulated radio."""

    def __init__(self, address, x=0.0, y=0.0, node=ANY_NODE, timeout=5.0):
        self.address = address
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.connect(address)
        self.timeout = timeout
        self.frames = []  # delivered frames read while waiting for something else
        self.id = node
        self._send(header(HELLO, node) + struct.pack("<dd", x, y))
        kind, node_id, body = self._await(WELCOME)
        self.id = node_id
        self.joined_ns, self.tick_ns, self.robots, self.max_frame = struct.unpack("<qqII", body)

    def _gone(self):
        return ConnectionError("no emulator at %s:%d (has its run ended?)" % self.address)

    def _send(self, data):
        try:
            self.sock.send(data)
        except ConnectionRefusedError:
            raise self._gone() from None

    def _read(self, timeout):
        self.sock.settimeout(timeout)
        try:
            d = self.sock.recv(2048)
        except socket.timeout:
            return None
        except ConnectionRefusedError:
            raise self._gone() from None
        if len(d) < 8 or d[:2] != b"WG":
            raise RadioError(0, "not a waggle datagram")
        _, kind, node = struct.unpack("<BBI", d[2:8])
        return kind, node, d[8:]

    def _await(self, want):
        deadline = time.monotonic() + self.timeout
        while True:
            left = deadline - time.monotonic()
            got = self._read(max(left, 0.0)) if left > 0 else None
            if got is None:
                raise TimeoutError("no answer from the emulator at %s:%d" % self.address)
            kind, node, body = got
            if kind == want:
                return got
            if kind == FRAME:
                self.frames.append(self._frame(body))
            elif kind == ERROR:
                raise RadioError(body[0], body[1:].decode("utf-8", "replace"))

    @staticmethod
    def _frame(body):
        arrived, sender, flags = struct.unpack("<qIB", body[:13])
        return Frame(arrived, sender, bool(flags & 1), bytes(body[13:]), time.monotonic())

    def move(self, x, y):
        """Reports the node's new position (m); no answer unless it is refused."""
        self._send(header(MOVE, self.id) + struct.pack("<dd", x, y))

    def send(self, data):
        """Broadcasts `data` (at most 32 bytes). Returns (simulated send time ns,
        refused): refused when the node already sent in this tick slot."""
        if len(data) > MAX_FRAME:
            raise ValueError("the radio carries at most %d bytes" % MAX_FRAME)
        self._send(header(SEND, self.id) + bytes(data))
        _, _, body = self._await(SENT)
        stamp, status, _length = struct.unpack("<qBB", body[:10])
        return stamp, status == 1

    def receive(self, timeout=0.0):
        """Frames delivered to the node: those already read, then any that
        arrive within `timeout` seconds."""
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            got = self._read(max(left, 0.0) if left > 0 else 0.0001)
            if got is None:
                break
            kind, _, body = got
            if kind == FRAME:
                self.frames.append(self._frame(body))
            elif kind == ERROR:
                raise RadioError(body[0], body[1:].decode("utf-8", "replace"))
            if left <= 0:
                continue
        out, self.frames = self.frames, []
        return out

    def close(self):
        """Leaves the radio (BYE) and closes the socket."""
        try:
            self.sock.send(header(BYE, self.id))
        except OSError:
            pass  # the emulator has gone: nothing to leave
        finally:
            self.sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
