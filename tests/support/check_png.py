#!/usr/bin/python3
"""Checks that files are valid PNGs of a given size, with no dependency beyond the standard
library: the signature, every chunk's CRC, an 8-bit RGB IHDR of WIDTH x HEIGHT, and IDAT data that
inflates to exactly HEIGHT rows of one filter byte and WIDTH x 3 bytes.
Usage: check_png.py WIDTH HEIGHT FILE...; prints "png ok: N files of WIDTHxHEIGHT"."""
import struct
import sys
import zlib


def check(path, width, height):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG (signature)")
    at, idat, ihdr, end = 8, b"", None, False
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        kind = data[at + 4:at + 8]
        body = data[at + 8:at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        if zlib.crc32(kind + body) != crc:
            sys.exit(f"{path}: bad CRC in chunk {kind!r}")
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            end = True
        at += 12 + length
    if ihdr is None or not end:
        sys.exit(f"{path}: no IHDR or IEND")
    w, h, depth, colour = ihdr[:4]
    if (w, h, depth, colour) != (width, height, 8, 2):
        sys.exit(f"{path}: {w}x{h}, depth {depth}, colour type {colour}; want {width}x{height} RGB8")
    if len(zlib.decompress(idat)) != height * (1 + 3 * width):
        sys.exit(f"{path}: the image data does not inflate to {height} rows")


def main():
    width, height, files = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3:]
    if not files:
        sys.exit("check_png.py: no files")
    for f in files:
        check(f, width, height)
    print(f"png ok: {len(files)} files of {width}x{height}")


main()
