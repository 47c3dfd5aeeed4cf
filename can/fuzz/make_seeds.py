#!/usr/bin/env python3
"""Writes the seed inputs of the fuzz corpus (can/fuzz/corpus/seed-*): for each
catalogue message a valid sequence of 17 frames (E2E Profile 11 counters 0..14,
the wrap to 0 and 1; values from the Python codec; one "cycle without data" flag),
so the fuzzer starts past the CRC check instead of having to find CRCs by chance,
and has the counter wrap to mutate. The CRCs depend on the E2E definition: rerun
after any change to it (.venv/bin/python can/fuzz/make_seeds.py). Record format:
see fuzz_decode.c. Longer runs (make fuzz) merge what they find into the same
directory."""
import os

from cranecan.catalogue import Catalogue     # installed by tools/setup.sh (pyproject.toml)

HERE = os.path.dirname(os.path.abspath(__file__))


def record(arb_id: int, data: bytes, flags: int = 0) -> bytes:
    return bytes([arb_id & 0xFF, ((arb_id >> 8) & 0x07) | flags, len(data)]) + data.ljust(8, b"\0")


def main() -> None:
    out = os.path.join(HERE, "corpus")
    os.makedirs(out, exist_ok=True)
    cat = Catalogue()
    for m in cat.db.messages:
        values = {}
        for s in m.signals:
            if s.name.startswith("E2e"):
                continue
            lo, hi = s.minimum or 0, s.maximum or 0
            values[s.name] = lo + (hi - lo) * 0.37 if s.scale != 1 else int(lo + (hi - lo) // 3)
        blob = bytes([0x32])
        for k in range(17):
            i, d = cat.encode(m.name, values)
            blob += record(i, d, 0x20 if k == 2 else 0)
        with open(os.path.join(out, f"seed-{m.name}"), "wb") as f:
            f.write(blob)


if __name__ == "__main__":
    main()
