"""The Python client's packet codec against tests/robots/packet_vectors.csv, the
vectors the C++ codec is tested on (PacketVectors.* in tests/robots/message_test.cc).

python3 codec_test.py SOURCE_DIR; exit 0 when every vector encodes and decodes."""

import csv
import os
import sys


def main(source_dir):
    sys.path.insert(0, os.path.join(source_dir, "net", "bridge", "clients"))
    import waggle_radio  # noqa: E402

    path = os.path.join(source_dir, "tests", "robots", "packet_vectors.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    failed = 0
    for n, r in enumerate(rows, start=1):
        fields = (int(r["x"]), int(r["y"]), int(r["state"]), int(r["entity"]))
        want = bytes.fromhex(r["bytes"])
        got = waggle_radio.encode_packet(*fields, float(r["tau"]))
        if got != want:
            print("vector %d (tau %s): encoded %s, expected %s" % (n, r["tau"], got.hex(), want.hex()))
            failed += 1
        decoded = waggle_radio.decode_packet(want)
        if decoded is None or decoded[:4] != fields or decoded[4] != want[5] / 255.0:
            print("vector %d: decoded %r from %s" % (n, decoded, want.hex()))
            failed += 1
    if not rows:
        print("no vectors in %s" % path)
        return 1
    print("%d passed, %d failed" % (len(rows) - failed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
