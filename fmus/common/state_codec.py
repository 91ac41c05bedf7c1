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
import re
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


MAX_DEPTH = 24
"""The deepest tree a state may hold (the project's own states are 5 deep)."""
MAX_NODES = 200_000
"""The most nodes a state's tree may hold (the 50-node beam's state has about 200)."""
_KINDS = ("int", "float", "nd", "tuple", "list", "dict", "dc")


def _unpack(node, data: memoryview, depth: int = 0, count: list | None = None):
    """The value of tree ``node``: every field checked for its type and range, so that a malformed
    tree (a blob whose checksum was recomputed) is a :class:`StateError` naming the field, never
    another exception."""
    count = count if count is not None else [0]
    count[0] += 1
    if depth > MAX_DEPTH or count[0] > MAX_NODES:
        raise StateError(f"a state nested deeper than {MAX_DEPTH} levels or of more than {MAX_NODES} nodes")
    if node is None or isinstance(node, (bool, str)):
        return node
    if not isinstance(node, dict) or len(node) != (2 if "dc" in node else 1):
        raise StateError(f"malformed state tree: {_brief(node)} is not a tagged value")
    kind = next(iter(node)) if "dc" not in node else "dc"
    value = node[kind] if kind in node else None
    if kind == "int":
        if type(value) is not int:
            raise StateError(f"malformed int in state: {_brief(value)}")
        return value
    if kind == "float":
        if type(value) is not str or len(value) > 32:
            raise StateError(f"malformed float in state: {_brief(value)}")
        try:
            return float.fromhex(value)
        except (ValueError, OverflowError):
            raise StateError(f"malformed float in state: {_brief(value)} is not a hexadecimal float") from None
    if kind == "nd":
        if not (isinstance(value, list) and len(value) == 3):
            raise StateError(f"malformed array in state: {_brief(value)}")
        offset, code, shape = value
        dt = _DTYPES.get(code) if type(code) is str else None
        if (dt is None or not isinstance(shape, list) or len(shape) > 8
                or not all(type(n) is int and 0 <= n <= len(data) for n in shape)):
            raise StateError(f"malformed array in state: {_brief(value)}")
        n = dt.itemsize
        for k in shape:
            n *= k
        if not (type(offset) is int and 0 <= offset and offset + n <= len(data)):
            raise StateError("an array outside the state's bytes")
        return np.frombuffer(data[offset:offset + n], dtype=dt).reshape(shape).copy()
    if kind in ("tuple", "list"):
        if not isinstance(value, list):
            raise StateError(f"malformed {kind} in state: {_brief(value)}")
        items = [_unpack(v, data, depth + 1, count) for v in value]
        return tuple(items) if kind == "tuple" else items
    if kind == "dict":
        if not isinstance(value, dict):
            raise StateError(f"malformed dict in state: {_brief(value)}")
        return {k: _unpack(v, data, depth + 1, count) for k, v in value.items()}
    if kind == "dc":
        name, fields = node.get("dc"), node.get("fields")
        cls = _REGISTERED.get(name) if type(name) is str else None
        if cls is None:
            raise StateError(f"unknown type {_brief(name)} in state")
        names = {f.name for f in dataclasses.fields(cls)}
        if not isinstance(fields, dict) or set(fields) != names:
            raise StateError(f"a {name} in state with fields {_brief(fields)}, not {sorted(names)}")
        return cls(**{k: _unpack(v, data, depth + 1, count) for k, v in fields.items()})
    raise StateError(f"unknown field {_brief(kind)} in state (known: {', '.join(_KINDS)})")


def _brief(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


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
    if _nesting(body[head:head + n]) > MAX_DEPTH * 2 + 8:
        raise StateError(f"a state nested deeper than {MAX_DEPTH} levels")
    try:
        header = json.loads(body[head:head + n].decode())
    except (UnicodeDecodeError, ValueError, RecursionError):
        raise StateError("malformed state header: not UTF-8 JSON") from None
    if not isinstance(header, dict) or set(header) != {"fmu", "version", "tree"}:
        raise StateError(f"malformed state header: fields {_brief(sorted(header) if isinstance(header, dict) else header)}"
                         ", not fmu, version and tree")
    if header["fmu"] != fmu:
        raise StateError(f"a state of {_brief(header['fmu'])}, not of {fmu!r}")
    if header["version"] != version:
        raise StateError(f"a state of code version {_brief(header['version'])}, this FMU is {version!r}")
    return _unpack(header["tree"], memoryview(body)[head + n:])


_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"')
_NOT_BRACKETS = bytes(c for c in range(256) if c not in b"[]{}")


def _nesting(text: bytes) -> int:
    """The deepest bracket nesting of JSON ``text`` (strings skipped), before the parser recurses into it."""
    depth = deepest = 0
    for c in _STRING.sub(b"", text).translate(None, _NOT_BRACKETS):
        depth += 1 if c in (0x5B, 0x7B) else -1
        if depth > deepest:
            deepest = depth
    return deepest


def incompatibility(saved, current, path: str = "state", nullable: frozenset = frozenset(),
                    seen: dict | None = None) -> str | None:
    """Why ``saved`` cannot be restored into an instance whose own state is ``current`` (another size:
    an array of another shape, another structure, a leaf of another type), or None.

    A part named in ``nullable`` (one that is None in a fresh instance: a history not yet started)
    may be None in ``saved``. Where it is None in ``current``, ``saved`` is held to the layout the part
    had when this instance last showed it, kept in ``seen`` (path -> value, filled here), or, in an
    instance that has never shown it, to numbers only."""
    seen = {} if seen is None else seen
    if path.rsplit(".", 1)[-1] in nullable:
        if current is not None:
            seen.setdefault(path, current)
        elif path in seen and saved is not None:
            return incompatibility(saved, seen[path], path, nullable, seen)
    if saved is None:
        return None if current is None or path.rsplit(".", 1)[-1] in nullable else f"{path} is None"
    if current is None:     # a part this instance has not started: the saved one may hold numbers only
        return None if _numeric(saved) else f"{path} holds {_brief(saved)}, not numbers"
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
            why = incompatibility(saved[k], current[k], f"{path}.{k}", nullable, seen)
            if why:
                return why
        return None
    if isinstance(current, (tuple, list)):
        if not isinstance(saved, (tuple, list)) or len(saved) != len(current):
            return f"{path} has another length"
        for i, (a, b) in enumerate(zip(saved, current)):
            why = incompatibility(a, b, f"{path}[{i}]", nullable, seen)
            if why:
                return why
        return None
    if dataclasses.is_dataclass(current):
        if type(saved) is not type(current):
            return f"{path} is not a {type(current).__name__}"
        return incompatibility(dataclasses.asdict(saved), dataclasses.asdict(current), path, nullable, seen)
    kind = _leaf_kind(current)
    if kind is not None and _leaf_kind(saved) != kind:
        return f"{path} is {_brief(saved)}, not a {kind}"
    return None


def _numeric(value) -> bool:
    """Whether ``value`` is numbers only: numbers, numeric arrays, and tuples and lists of them."""
    if isinstance(value, (tuple, list)):
        return all(_numeric(v) for v in value)
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "fib"
    return value is None or _leaf_kind(value) == "number"


def _leaf_kind(value) -> str | None:
    """'bool', 'number' or 'string' for a scalar leaf (an int and a float are both numbers: a value
    may start as an int and become a float), else None."""
    if isinstance(value, (bool, np.bool_)):
        return "bool"
    if isinstance(value, (int, np.integer, float, np.floating)):
        return "number"
    if isinstance(value, str):
        return "string"
    return None
