"""Reading the TOML files users write (plans, mapping files, duty files):
every way one can be unusable is one line naming the file."""

from __future__ import annotations

import tomllib
from pathlib import Path


def read_toml(path: Path, error, what: str) -> dict:
    """The table in ``path``; ``error(message)`` makes the exception raised
    for an unreadable file, one that is not UTF-8 TOML, or one nested too
    deeply for the parser (tomllib recurses once per level)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    return parse_toml(raw, path, error, what)


def parse_toml(raw: bytes, path: Path, error, what: str) -> dict:
    """:func:`read_toml` on the bytes already read from ``path``."""
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise error(f"{path}: not a valid TOML file: {exc}") from None
    except RecursionError:
        raise error(f"{path}: not a {what}: its arrays or tables are nested too deeply") from None
