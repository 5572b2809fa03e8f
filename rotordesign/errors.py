"""Errors in user input (model and study files), reported as ``FILE: field.path: reason``."""

from __future__ import annotations


class InputError(Exception):
    """Invalid input in a file: the CLI prints it on one line and exits with code 2."""

    def __init__(self, file: str, path: str, reason: str):
        self.file, self.path, self.reason = str(file), path, reason
        super().__init__(str(self))

    def __str__(self) -> str:  # one line whatever the file held (a key may contain a newline)
        where = f"{self.file}: {self.path}" if self.path else self.file
        return " ".join(f"{where}: {self.reason}".splitlines())

    def __reduce__(self):  # picklable across processes (the default would pass one argument)
        return (InputError, (self.file, self.path, self.reason))


def join(path: str, key: str | int) -> str:
    """Extend a field path: ``join("shaft", 1) == "shaft[1]"``, ``join("a", "b") == "a.b"``."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    key = str(key)
    if not key or not key.isprintable():  # '' or a newline: quoted, so the path reads clearly
        return f"{path}[{key!r}]"
    return f"{path}.{key}" if path else key


def unknown_key(key: object, allowed) -> str:
    """Reason for an unknown key: the allowed ones, and the likely intended one."""
    allowed = sorted(allowed)
    return f"unknown key (allowed: {', '.join(allowed) or 'none'}){did_you_mean(key, allowed)}"


def did_you_mean(key: object, allowed) -> str:
    """'; did you mean 'X'?' for the allowed key that ``key`` most likely meant, else ''. The
    case is ignored first (``c`` for the clearance ``C``: difflib rates the pair 0), then
    difflib's closest match of the lower-cased names."""
    import difflib

    by_lower = {str(a).lower(): str(a) for a in allowed}
    k = str(key).lower()
    if k in by_lower:
        return f"; did you mean {by_lower[k]!r}?"
    # then letters typed for the digits they look like (Bearing_O for Bearing_0: difflib rates
    # Bearing_2 as close), then difflib
    looks = {a.translate(LOOKALIKE): a for a in by_lower}
    if k.translate(LOOKALIKE) in looks:
        return f"; did you mean {by_lower[looks[k.translate(LOOKALIKE)]]!r}?"
    close = difflib.get_close_matches(k, list(by_lower), 1, 0.6)
    return f"; did you mean {by_lower[close[0]]!r}?" if close else ""


LOOKALIKE = str.maketrans("oli", "011")  # lower-case letters read as the digits they resemble
