"""TOML in and out: ``tomllib`` (Python 3.11+) or its backport ``tomli`` (3.10) to read, ``tomli-w`` to
write (``tlp-cosim show``). One place, so that every reader of presets and scenarios works alike."""
from __future__ import annotations

try:
    import tomllib as _toml
except ModuleNotFoundError:          # Python 3.10
    import tomli as _toml

__all__ = ["loads", "dumps", "annotated", "TOMLDecodeError"]

TOMLDecodeError = _toml.TOMLDecodeError


def loads(text: str) -> dict:
    """The TOML document ``text`` as a dict."""
    return _toml.loads(text)


def dumps(data: dict) -> str:
    """``data`` as a TOML document (tomli-w)."""
    import tomli_w
    return tomli_w.dumps(data)


def annotated(data: dict, notes: dict) -> str:
    """``data`` ({section: {key: value}}) as TOML with a comment after each key: ``notes[section][key]``
    (its unit, meaning and range), so that a file shows every key with what it means."""
    import tomli_w
    lines = []
    for section, values in data.items():
        lines.append(f"[{section}]")
        for key, value in values.items():
            text = tomli_w.dumps({key: value}).strip()
            note = notes.get(section, {}).get(key)
            lines.append(f"{text}  # {note}" if note else text)
        lines.append("")
    return "\n".join(lines)
