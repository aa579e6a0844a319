"""waggle view --live end to end: the server beside a live run.

    python3 live_test.py WAGGLE SOURCE_DIR

Runs `waggle view --live scenarios/set9.ini --speed 16 --ticks 60` and checks
that /favicon.ico answers 204 No Content (not 404); that the WebSocket's
first message is {"live":true,"speed":16}, then the recording's bytes and
{"done":true}, the recording whole (its end frame last); that at the run's
end it says so and keeps serving (a page opened later gets the run from
the start); and that Ctrl-C then stops the server with exit 0 without
claiming to stop a run. Exit 0 when every check holds; each is printed.
"""

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ws_client import ws_messages  # noqa: E402

waggle, source = sys.argv[1:3]
failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures += 1


def http_status(url):
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


proc = subprocess.Popen([waggle, "view", "--live", os.path.join(source, "scenarios", "set9.ini"), "--speed", "16",
                         "--ticks", "60", "--record-every", "5"],
                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
lines = []
reader = threading.Thread(target=lambda: lines.extend(iter(proc.stdout.readline, "")), daemon=True)
reader.start()


def wait_for(pattern, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        for ln in list(lines):
            m = re.search(pattern, ln)
            if m:
                return m
        time.sleep(0.05)
    return None


try:
    m = wait_for(r"at (http://127\.0\.0\.1:(\d+)/)", 20)
    check(m is not None, "view --live prints its page's address")
    if m is None:
        raise SystemExit(1)
    url, port = m.group(1), int(m.group(2))
    status, body = http_status(url + "favicon.ico")
    check(status == 204 and body == b"", "/favicon.ico answers 204 No Content (got %d)" % status)
    status, _ = http_status(url + "no-such-page")
    check(status == 404, "another path is still 404 (got %d)" % status)

    msgs = ws_messages("127.0.0.1", port)
    check(msgs and msgs[0][0] == 1 and json.loads(msgs[0][1]) == {"live": True, "speed": 16},
          "the feed's first message is {\"live\":true,\"speed\":16}: %r" % (msgs[0] if msgs else None,))
    data = b"".join(d for op, d in msgs if op == 2)
    check(msgs and msgs[-1] == (1, b'{"done":true}'), "the feed ends with {\"done\":true}")
    check(data[:8] == b"WAGGLREC" and len(data) > 1000, "the feed carries the recording (%d bytes)" % len(data))
    sys.path.insert(0, os.path.join(source, "tests", "experiment"))
    import read_recording  # noqa: E402
    rec = read_recording.decode(data)
    check(rec["end"]["ticks"] == 60 and rec["ticks"][-1]["tick"] == 60,
          "the streamed recording is whole: ticks 0..60 and its end frame")

    ended = wait_for(r"waggle view: the run ended; the page stays served at " + re.escape(url), 20)
    check(ended is not None, "at the run's end it says so and that the page stays served")
    time.sleep(0.5)
    check(proc.poll() is None, "the server outlives the run")
    later = ws_messages("127.0.0.1", port)
    check(b"".join(d for op, d in later if op == 2) == data, "a page opened after the end gets the whole run")
    # A client that reads the whole feed but never answers the closing
    # handshake must not hold up Ctrl-C.
    import base64
    import socket
    mute = socket.create_connection(("127.0.0.1", port))
    mute.sendall(("GET /ws HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                  "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n\r\n" %
                  base64.b64encode(os.urandom(16)).decode()).encode())
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    try:
        rc = proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        rc = None
    check(rc is not None, "Ctrl-C stops the server within 10 s though a client never answers its closing handshake")
    mute.close()
    if rc is None:
        rc = proc.wait(timeout=120)
    reader.join(timeout=5)
    out = "".join(lines)
    check(rc == 0, "Ctrl-C after the end stops the server with exit 0 (exit %d)" % rc)
    check("stopping the server (the run had ended)" in out and "stopping the live run" not in out,
          "Ctrl-C after the end says the server stops, not the run: " + out.strip().splitlines()[-1])
finally:
    if proc.poll() is None:
        proc.kill()
print("%d failures" % failures)
sys.exit(1 if failures else 0)
