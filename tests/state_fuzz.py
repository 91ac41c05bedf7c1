"""Mutated FMU states fed to an FMU through plain fmpy, as a crafted blob would reach another tool.

Run as a child process by tests/test_fmi_state_machine.py (a crash or a hang there must not take the
test session with it): ``python tests/state_fuzz.py FMU N SEED``. It prints one JSON line: the count of
each status, the refusals' reasons (their first words), and the refusals that gave no reason.

The mutations are of three kinds: bytes flipped or cut (the checksum refuses them), and, the most of
them, the state's JSON tree changed at a random place with the checksum computed again, which only
the strict parser can refuse (fmus/common/state_codec.py).
"""
from __future__ import annotations

import copy
import ctypes
import hashlib
import json
import random
import struct
import sys
from collections import Counter

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
    fmi2CallbackFreeMemoryTYPE

MAGIC = b"TLPSTATE"
HEAD = len(MAGIC) + 6


def split(blob: bytes):
    body = blob[:-32]
    n = struct.unpack("<HI", body[len(MAGIC):HEAD])[1]
    return json.loads(body[HEAD:HEAD + n]), body[HEAD + n:]


def join(header, arrays: bytes, raw: bytes | None = None) -> bytes:
    text = raw if raw is not None else json.dumps(header, separators=(",", ":")).encode()
    body = MAGIC + struct.pack("<HI", 1, len(text)) + text + arrays
    return body + hashlib.sha256(body).digest()


def nodes(tree, path=()):
    """Every (path, node) of a JSON tree."""
    yield path, tree
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from nodes(v, path + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from nodes(v, path + (i,))


def changes(a, b, path="") -> list[str]:
    """Where tree ``b`` differs from ``a``, each as 'path: kind': 'number' where a number (a tagged int or
    float, or an array read from other bytes) became another number, 'none' where a part became None,
    else 'other'."""
    if a == b:
        return []
    numeric = (lambda x: isinstance(x, dict) and len(x) == 1 and (
        (type(x.get("int")) is int) or (type(x.get("float")) is str and _hexfloat(x["float"]))))
    if b is None:
        return [f"{path}: none"]
    if numeric(a) and numeric(b):
        return [f"{path}: number"]
    same_array = (lambda x, y: isinstance(x, dict) and isinstance(y, dict) and set(x) == set(y) == {"nd"}
                  and isinstance(x["nd"], list) and isinstance(y["nd"], list) and x["nd"][1:] == y["nd"][1:])
    if same_array(a, b):                            # other bytes of the state read as the same array
        return [f"{path}: number"]
    if isinstance(a, dict) and isinstance(b, dict) and set(a) == set(b):
        return [c for k in a for c in changes(a[k], b[k], f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [c for i, (x, y) in enumerate(zip(a, b)) for c in changes(x, y, f"{path}[{i}]")]
    return [f"{path}: other {str(a)[:30]} -> {str(b)[:30]}"]


def _hexfloat(text: str) -> bool:
    try:
        float.fromhex(text)
        return True
    except ValueError:
        return False


def hostile(rng: random.Random):
    """A value that a crafted state might hold in place of any node."""
    pick = rng.choice([
        "abc", "zz1.8p+3", "0x1.8p+99999", "", "\u00e9" * 50, 10 ** 40, -1, 0, 2 ** 63, 1.5, -0.0, None, True,
        [], [1, 2], {}, {"bogus": 1}, {"int": "7"}, {"int": 1.5}, {"float": 3.0}, {"float": "nan"},
        {"float": "0x" + "f" * 100}, {"nd": [-8, "f8", [3]]}, {"nd": [0, "f4", [2]]}, {"nd": [0, "f8", [10 ** 12]]},
        {"nd": [0, "f8", [-3]]}, {"nd": [0, "f8", [1] * 40]}, {"nd": "x"}, {"nd": [0, "O", [1]]},
        {"dc": "Evil", "fields": {}}, {"dc": "StepCompliance", "fields": {"position": None}},
        {"dc": "StepCompliance"}, {"tuple": "abc"}, {"list": {"a": 1}}, {"dict": [1, 2]}, {"dict": {"a": None}},
        {"int": 1, "float": "0x1p0"}, "deep",
    ])
    if pick == "deep":                              # nested past the parser's bound, or far past it
        for _ in range(rng.choice([30, 100, 5000])):
            pick = {"list": [pick]}
    return pick


def mutate(rng: random.Random, blob: bytes) -> bytes:
    header, arrays = split(blob)
    r = rng.random()
    if r < 0.07:
        b = bytearray(blob)
        for _ in range(rng.randint(1, 4)):
            b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
        return bytes(b)
    if r < 0.12:
        return blob[:rng.randrange(len(blob))]
    if r < 0.15:                                    # arrays cut, checksum recomputed
        return join(header, arrays[:rng.randrange(len(arrays) + 1)])
    if r < 0.18:                                    # header fields
        h = copy.deepcopy(header)
        key = rng.choice(["fmu", "version", "tree", "extra"])
        if key == "extra" or rng.random() < 0.5:
            h[key] = hostile(rng)
        else:
            h.pop(key)
        return join(h, arrays)
    if r < 0.20:                                    # not JSON at all
        text = json.dumps(header).encode()
        cut = rng.randrange(len(text))
        return join(None, arrays, text[:cut] + bytes([rng.randrange(256)]) + text[cut + 1:])
    h = copy.deepcopy(header)
    paths = [p for p, _ in nodes(header["tree"]) if p]   # of the good state: a mutated one may be 5000 deep
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        path = rng.choice(paths)
        parent = h["tree"]
        try:
            for k in path[:-1]:
                parent = parent[k]
            parent[path[-1]]
        except (KeyError, IndexError, TypeError):   # under a node an earlier mutation replaced
            continue
        if not isinstance(parent, (dict, list)):
            continue
        last = path[-1]
        if isinstance(parent, dict) and rng.random() < 0.15:
            parent.pop(last)
        elif isinstance(parent, dict) and rng.random() < 0.1:
            parent["unknown_" + str(rng.randrange(9))] = hostile(rng)
        else:
            parent[last] = hostile(rng)
    return join(h, arrays)


def main(path: str, n: int, seed: int) -> None:
    sys.setrecursionlimit(50_000)      # the fuzzer itself writes trees 5000 deep
    md = read_model_description(path)
    log: list[str] = []
    libc = ctypes.CDLL(None)
    libc.calloc.restype, libc.calloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: log.append(msg.decode(errors="replace")))
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(libc.calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(libc.free)
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="fuzz")
    f.instantiate(callbacks=cb, loggingOn=True)
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.exitInitializationMode()
    for i in range(4):
        f.doStep(i * 0.05, 0.05)
    good = bytes(f.serializeFMUstate(f.getFMUstate()))
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"
            and v.name != "physics_wall_time"]
    f.doStep(0.2, 0.05)
    want = f.getReal(outs)

    rng = random.Random(seed)
    status, reasons, silent, accepted = Counter(), Counter(), [], []
    for i in range(n):
        blob = mutate(rng, good)
        k = len(log)
        try:
            f.setFMUstate(f.deSerializeFMUstate(blob))
            status["ok"] += 1
            accepted.append(changes(split(good)[0], split(blob)[0]))
        except FMICallException as exc:
            status[str(exc).rsplit("(", 1)[-1].rstrip(").")] += 1
            why = [m for m in log[k:] if "setFMUstate:" in m]
            if not why or any("internal error" in m for m in log[k:]):
                silent.append((i, log[k:][:2]))
            else:
                reasons[why[0].split("setFMUstate: ", 1)[1][:40]] += 1
        if i % 1000 == 999:                         # the instance still restores and steps as before
            k = len(log)
            try:
                f.setFMUstate(f.deSerializeFMUstate(good))
            except FMICallException:
                raise SystemExit(f"the good state is refused after {i + 1} mutated ones: {log[k:]}")
            f.doStep(0.2, 0.05)
            assert f.getReal(outs) == want, "the good state no longer restores the same future"
    f.setFMUstate(f.deSerializeFMUstate(good))
    f.doStep(0.2, 0.05)
    same = f.getReal(outs) == want
    f.terminate()
    f.freeInstance()
    print(json.dumps({"n": n, "status": status, "reasons": reasons, "silent": silent[:20], "n_silent": len(silent),
                      "same_future": same, "accepted_changes": accepted}))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
