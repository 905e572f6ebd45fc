#!/usr/bin/python3
"""Writes the malformed inputs of the command-line tests (tests/CMakeLists.txt, fixture
bad_inputs) into OUT, from the committed tiny frame and golden model. Standard library only.

  make_bad_inputs.py DATA OUT    (DATA = tests/data)
"""

import json
import os
import struct
import sys
import zlib


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png(width, height, bit_depth, colour_type, raw_rows=None):
    """A PNG; raw_rows None: the signature and IHDR only (a header that claims the size)."""
    out = b"\x89PNG\r\n\x1a\n" + chunk(
        b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0))
    if raw_rows is None:
        return out
    return out + chunk(b"IDAT", zlib.compress(raw_rows)) + chunk(b"IEND", b"")


def rewrite_metadata(src, dst, edit):
    """A copy of the safetensors file `src` whose __metadata__ went through edit(dict)."""
    with open(src, "rb") as f:
        blob = f.read()
    (n,) = struct.unpack("<Q", blob[:8])
    header = json.loads(blob[8:8 + n])
    edit(header["__metadata__"])
    text = json.dumps(header).encode()
    text += b" " * (-len(text) % 8)
    with open(dst, "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + blob[8 + n:])


def main(data, out):
    os.makedirs(out, exist_ok=True)
    w = lambda name, b: open(os.path.join(out, name), "wb").write(b)  # noqa: E731
    # A colour PNG header claiming 16384 x 16384 with no pixel data: only a reader that checks
    # the size against the model before decoding gives the size error.
    w("rgb_16384.png", png(16384, 16384, 8, 2))
    w("depth_16384.png", png(16384, 16384, 16, 0))
    # The tiny frame's depth with one byte of compressed data flipped (its CRC no longer fits).
    with open(os.path.join(data, "frame_tiny", "depth.png"), "rb") as f:
        depth = bytearray(f.read())
    idat = depth.index(b"IDAT")
    depth[idat + 4 + 40] ^= 0x01
    w("depth_flipped.png", bytes(depth))
    # A depth image with no measurement anywhere (64 x 48, 16-bit zeros): an unusable frame.
    w("depth_zero.png", png(64, 48, 16, 0, b"".join(b"\0" + b"\0" * 128 for _ in range(48))))
    # A greyscale 8-bit PNG for --rgb.
    w("grey.png", png(64, 48, 8, 0, b"".join(b"\0" + bytes(range(64)) for _ in range(48))))
    cameras = {
        "camera_fx.json": {"fx": 1e-30, "fy": 100, "cx": 32, "cy": 24, "depth_scale": 0.1},
        "camera_cx.json": {"fx": 100, "fy": 100, "cx": 1e30, "cy": 24, "depth_scale": 0.1},
        "camera_depth_scale.json": {"fx": 100, "fy": 100, "cx": 32, "cy": 24,
                                    "depth_scale": 1e-300},
        "camera_16384.json": {"fx": 10000, "fy": 10000, "cx": 8192, "cy": 8192,
                              "depth_scale": 0.1},
        "camera_width_only.json": {"fx": 100, "fy": 100, "cx": 32, "cy": 24, "depth_scale": 0.1,
                                   "width": 64},
    }
    for name, cam in cameras.items():
        w(name, json.dumps(cam).encode())
    model = os.path.join(data, "golden_tiny", "model.pvn3d")

    def huge(meta):
        c = json.loads(meta["config"])
        c["height"] = c["width"] = 65536
        meta["config"] = json.dumps(c)
    rewrite_metadata(model, os.path.join(out, "model_65536.pvn3d"), huge)

    def far_keypoint(meta):
        objects = json.loads(meta["objects"])
        objects[0]["keypoints"][0] = [1e30, 0, 0]
        meta["objects"] = json.dumps(objects)
    rewrite_metadata(model, os.path.join(out, "model_keypoint.pvn3d"), far_keypoint)

    def newline_name(meta):
        classes = json.loads(meta["classes"])
        classes[1] = "evil\nname"
        meta["classes"] = json.dumps(classes)
    rewrite_metadata(model, os.path.join(out, "model_name.pvn3d"), newline_name)
    print(f"make_bad_inputs: wrote {len(os.listdir(out))} files to {out}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
