#!/usr/bin/env python3
"""Extract the uncompressed ELF vmlinux from a Debian x86 bzImage (xz payload).

QEMU boots the ELF directly through its PVH entry point, which skips the
in-guest xz decompression (about 3 s under TCG emulation on every boot).
Usage: extract-vmlinux.py BZIMAGE OUT
"""
import lzma
import os
import sys


def main() -> int:
    src, dst = sys.argv[1], sys.argv[2]
    data = open(src, "rb").read()
    magic = b"\xfd7zXZ\x00"
    i = data.find(magic)
    while i >= 0:
        try:
            out = lzma.LZMADecompressor().decompress(data[i:])
        except lzma.LZMAError:
            out = b""
        if out[:4] == b"\x7fELF":
            tmp = dst + ".tmp"
            with open(tmp, "wb") as f:
                f.write(out)
            os.replace(tmp, dst)  # atomic: a half-written kernel is never used
            print(f"vmlinux: {len(out)} bytes")
            return 0
        i = data.find(magic, i + 1)
    print("extract-vmlinux: no xz-compressed ELF payload found", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
