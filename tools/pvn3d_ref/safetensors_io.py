"""Reading and writing safetensors files without the `safetensors` package (not in Debian).

The format: an 8-byte little-endian header length N, N bytes of JSON (padded with spaces to a
multiple of 8 here, as the model file format asks), then the raw little-endian tensor data at the
[begin, end) offsets the header gives. Metadata values must be strings.
"""

import json
import struct

import numpy as np

DTYPES = {"F32": np.float32, "F64": np.float64, "I32": np.int32, "I64": np.int64,
          "U8": np.uint8, "F16": np.float16}
_NAMES = {np.dtype(v).newbyteorder("<"): k for k, v in DTYPES.items()}
MAX_HEADER = 100 << 20  # refuse absurd header lengths before allocating them


def _as_array(value):
    if hasattr(value, "detach"):  # a torch tensor
        value = value.detach().cpu().contiguous().numpy()
    return np.ascontiguousarray(value)


def dumps(tensors, metadata=None):
    """The bytes of a safetensors file holding `tensors` (name -> array) in the given order."""
    header, chunks, offset = {}, [], 0
    if metadata:
        for k, v in metadata.items():
            if not isinstance(k, str) or not isinstance(v, str):
                raise TypeError(f"metadata {k!r}: keys and values must be strings")
        header["__metadata__"] = dict(metadata)
    for name, value in tensors.items():
        if name == "__metadata__":
            raise ValueError("'__metadata__' is not a tensor name")
        a = _as_array(value)
        a = a.astype(a.dtype.newbyteorder("<"), copy=False)
        if a.dtype not in _NAMES:
            raise TypeError(f"tensor {name}: dtype {a.dtype} is not supported")
        data = a.tobytes()
        header[name] = {"dtype": _NAMES[a.dtype], "shape": list(a.shape),
                        "data_offsets": [offset, offset + len(data)]}
        chunks.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 8)
    return struct.pack("<Q", len(text)) + text + b"".join(chunks)


def save(path, tensors, metadata=None):
    with open(path, "wb") as f:
        f.write(dumps(tensors, metadata))


def loads(blob, what="safetensors data"):
    """(tensors: name -> numpy array, metadata: dict) from the bytes of a file; every structural
    problem raises ValueError naming the tensor or field."""
    if len(blob) < 8:
        raise ValueError(f"{what}: shorter than the 8-byte header length")
    (n,) = struct.unpack("<Q", blob[:8])
    if n > MAX_HEADER or 8 + n > len(blob):
        raise ValueError(f"{what}: header length {n} points past the end of the file")
    try:
        header = json.loads(blob[8:8 + n].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{what}: header is not JSON ({e})") from None
    if not isinstance(header, dict):
        raise ValueError(f"{what}: header is not a JSON object")
    metadata = header.pop("__metadata__", {}) or {}
    if not isinstance(metadata, dict) or not all(isinstance(v, str) for v in metadata.values()):
        raise ValueError(f"{what}: __metadata__ must map strings to strings")
    data = memoryview(blob)[8 + n:]
    tensors, spans = {}, []
    for name, info in header.items():
        if not isinstance(info, dict):
            raise ValueError(f"{what}: tensor {name}: entry is not an object")
        dtype = info.get("dtype")
        if dtype not in DTYPES:
            raise ValueError(f"{what}: tensor {name}: unsupported dtype {dtype!r}")
        shape = info.get("shape")
        if not isinstance(shape, list) or not all(
                isinstance(d, int) and not isinstance(d, bool) and d >= 0 for d in shape):
            raise ValueError(f"{what}: tensor {name}: shape {shape!r} is not a list of sizes")
        offs = info.get("data_offsets")
        if (not isinstance(offs, list) or len(offs) != 2 or not all(isinstance(o, int) for o in offs)
                or not 0 <= offs[0] <= offs[1] <= len(data)):
            raise ValueError(f"{what}: tensor {name}: data_offsets {offs!r} leave the data section")
        itemsize = np.dtype(DTYPES[dtype]).itemsize
        if offs[1] - offs[0] != itemsize * int(np.prod(shape, dtype=np.int64)):
            raise ValueError(f"{what}: tensor {name}: {offs[1] - offs[0]} bytes do not fit "
                             f"shape {shape} of {dtype}")
        spans.append((offs[0], offs[1], name))
        a = np.frombuffer(data[offs[0]:offs[1]], dtype=np.dtype(DTYPES[dtype]).newbyteorder("<"))
        tensors[name] = a.reshape(shape).astype(DTYPES[dtype])
    spans.sort()
    for (b0, e0, n0), (b1, _, n1) in zip(spans, spans[1:]):
        if b1 < e0:
            raise ValueError(f"{what}: tensors {n0} and {n1} overlap")
    return tensors, metadata


def load(path):
    with open(path, "rb") as f:
        return loads(f.read(), what=str(path))
