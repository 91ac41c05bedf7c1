"""FMU states as bytes that cannot run code: for ``fmi2SerializeFMUstate`` / ``fmi2DeSerializeFMUstate``.

pickle, which pythonfmu leaves to the FMU, runs whatever a crafted blob asks for in the importer's
process. A state here is a tree of dicts (str keys), lists, tuples, None, bools, ints, floats,
strings, numpy arrays of float64, int64 or bool, and the few dataclasses registered with
:func:`register`; it is written as

    b"TLPSTATE" | format (u16) | header length (u32) | header (UTF-8 JSON) | array bytes | SHA-256

where the header names the FMU, the version of its code and the tree, the arrays standing in it as
(offset, dtype, shape) into the bytes after it. Decoding parses JSON and copies array bytes:
nothing is imported, called or evaluated. A blob of another FMU, of another version of the code,
truncated, altered or of another format is refused with :class:`StateError` saying which.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import struct

import numpy as np

__all__ = ["StateError", "encode", "decode", "incompatibility", "register", "FORMAT"]

MAGIC = b"TLPSTATE"
FORMAT = 1
_DTYPES = {"f8": np.dtype("<f8"), "i8": np.dtype("<i8"), "b1": np.dtype("|b1")}
_DIGEST = 32
_REGISTERED: dict[str, type] = {}


class StateError(ValueError):
    """Bytes that are not a state of this FMU and version."""


def register(cls):
    """Allow dataclass ``cls`` in a state (by its name, with its fields)."""
    _REGISTERED[cls.__name__] = cls
    return cls


def _code(a: np.ndarray) -> str:
    for name, dt in _DTYPES.items():
        if a.dtype.kind == dt.kind and a.dtype.itemsize == dt.itemsize:
            return name
    raise StateError(f"an array of dtype {a.dtype} cannot be part of a state")


def _pack(obj, blobs: list, size: list):
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)):
        return {"int": int(obj)}
    if isinstance(obj, (float, np.floating)):
        return {"float": float(obj).hex()}     # exact, and NaN and inf survive
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        code = _code(a)
        data = a.astype(_DTYPES[code], copy=False).tobytes()
        entry = {"nd": [size[0], code, list(a.shape)]}
        blobs.append(data)
        size[0] += len(data)
        return entry
    if isinstance(obj, tuple):
        return {"tuple": [_pack(v, blobs, size) for v in obj]}
    if isinstance(obj, list):
        return {"list": [_pack(v, blobs, size) for v in obj]}
    if isinstance(obj, dict):
        if not all(isinstance(k, str) for k in obj):
            raise StateError("a state's dict keys must be strings")
        return {"dict": {k: _pack(v, blobs, size) for k, v in obj.items()}}
    if dataclasses.is_dataclass(obj) and type(obj).__name__ in _REGISTERED:
        return {"dc": type(obj).__name__,
                "fields": {f.name: _pack(getattr(obj, f.name), blobs, size) for f in dataclasses.fields(obj)}}
    raise StateError(f"a {type(obj).__name__} cannot be part of a state")


def _unpack(node, data: memoryview):
    if node is None or isinstance(node, (bool, str)):
        return node
    if not isinstance(node, dict) or len(node) not in (1, 2):
        raise StateError("malformed state tree")
    if "int" in node:
        return int(node["int"])
    if "float" in node:
        return float.fromhex(node["float"])
    if "nd" in node:
        offset, code, shape = node["nd"]
        dt = _DTYPES.get(code)
        if dt is None or not all(isinstance(n, int) and n >= 0 for n in shape):
            raise StateError("malformed array in state")
        n = int(np.prod(shape, dtype=np.int64)) * dt.itemsize
        if not (isinstance(offset, int) and 0 <= offset and offset + n <= len(data)):
            raise StateError("an array outside the state's bytes")
        return np.frombuffer(data[offset:offset + n], dtype=dt).reshape(shape).copy()
    if "tuple" in node:
        return tuple(_unpack(v, data) for v in node["tuple"])
    if "list" in node:
        return [_unpack(v, data) for v in node["list"]]
    if "dict" in node:
        return {str(k): _unpack(v, data) for k, v in node["dict"].items()}
    if "dc" in node:
        cls = _REGISTERED.get(node["dc"])
        if cls is None:
            raise StateError(f"unknown type {node['dc']!r} in state")
        return cls(**{k: _unpack(v, data) for k, v in node["fields"].items()})
    raise StateError("malformed state tree")


def encode(state, fmu: str, version: str) -> bytes:
    """The bytes of ``state`` of FMU ``fmu`` (its model identifier) at code ``version``."""
    blobs, size = [], [0]
    tree = _pack(state, blobs, size)
    header = json.dumps({"fmu": fmu, "version": version, "tree": tree}, separators=(",", ":")).encode()
    body = MAGIC + struct.pack("<HI", FORMAT, len(header)) + header + b"".join(blobs)
    return body + hashlib.sha256(body).digest()


def decode(blob: bytes, fmu: str, version: str):
    """The state in ``blob``, if it is a state of FMU ``fmu`` at code ``version``; else :class:`StateError`."""
    blob = bytes(blob)
    head = len(MAGIC) + 6
    if len(blob) < head + _DIGEST or not blob.startswith(MAGIC):
        raise StateError("not a tlp-cosim FMU state")
    body, digest = blob[:-_DIGEST], blob[-_DIGEST:]
    if hashlib.sha256(body).digest() != digest:
        raise StateError("the state's checksum does not match: truncated or altered")
    fmt, n = struct.unpack("<HI", body[len(MAGIC):head])
    if fmt != FORMAT:
        raise StateError(f"state format {fmt}, this FMU reads format {FORMAT}")
    if head + n > len(body):
        raise StateError("truncated state header")
    try:
        header = json.loads(body[head:head + n].decode())
    except (UnicodeDecodeError, ValueError):
        raise StateError("malformed state header") from None
    if not isinstance(header, dict) or "tree" not in header:
        raise StateError("malformed state header")
    if header.get("fmu") != fmu:
        raise StateError(f"a state of {header.get('fmu')!r}, not of {fmu!r}")
    if header.get("version") != version:
        raise StateError(f"a state of code version {header.get('version')!r}, this FMU is {version!r}")
    return _unpack(header["tree"], memoryview(body)[head + n:])


def incompatibility(saved, current, path: str = "state") -> str | None:
    """Why ``saved`` cannot be restored into an instance whose own state is ``current`` (another size:
    an array of another shape, another structure), or None. A leaf that is None on one side (a history
    not yet started) is no conflict."""
    if saved is None or current is None:
        return None
    if isinstance(current, np.ndarray):
        if not isinstance(saved, np.ndarray):
            return f"{path} is not an array"
        if saved.shape != current.shape or saved.dtype.kind != current.dtype.kind:
            return f"{path} has shape {saved.shape}, this instance's {current.shape}"
        return None
    if isinstance(current, dict):
        if not isinstance(saved, dict) or set(saved) != set(current):
            return f"{path} has other entries"
        for k in current:
            why = incompatibility(saved[k], current[k], f"{path}.{k}")
            if why:
                return why
        return None
    if isinstance(current, (tuple, list)):
        if not isinstance(saved, (tuple, list)) or len(saved) != len(current):
            return f"{path} has another length"
        for i, (a, b) in enumerate(zip(saved, current)):
            why = incompatibility(a, b, f"{path}[{i}]")
            if why:
                return why
        return None
    if dataclasses.is_dataclass(current):
        if type(saved) is not type(current):
            return f"{path} is not a {type(current).__name__}"
        return incompatibility(dataclasses.asdict(saved), dataclasses.asdict(current), path)
    return None
