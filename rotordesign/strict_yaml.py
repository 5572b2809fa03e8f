"""Read YAML strictly: one :class:`InputError` per problem, with line numbers.

Differs from ``yaml.safe_load`` in two ways that matter for engineers' files: a duplicate key is
an error (PyYAML silently keeps the last one), and ``1e6`` is a number (YAML 1.1 needs ``1.0e6``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from rotordesign.errors import InputError, join


class StrictLoader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e6`` / ``-2E-3`` as floats (YAML 1.2 style)."""


StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML file; syntax errors and duplicate keys raise :class:`InputError`."""
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise InputError(file, "", f"cannot read: {e.strerror or e}") from None
    loader = StrictLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_duplicates(node, file, "", set())
        return loader.construct_document(node)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = " ".join(p for p in (e.context, e.problem) if p)
        if e.context_mark and mark and e.context_mark.line != mark.line:
            problem += f" (opened at line {e.context_mark.line + 1})"
        raise InputError(file, where, f"YAML syntax error: {problem}") from None
    except yaml.YAMLError as e:
        raise InputError(file, "", f"YAML error: {e}") from None
    finally:
        loader.dispose()


def _check_duplicates(node: yaml.Node, file: str, path: str, seen: set[int]) -> None:
    if id(node) in seen:  # an alias: already checked where it was defined
        return
    seen.add(id(node))
    if isinstance(node, yaml.MappingNode):
        first: dict[str, tuple[int, int]] = {}
        for key_node, value_node in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # `<<: *base` may be overridden
                continue
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node.id)
            at = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
            if key in first:
                where = _where(at, first[key])
                raise InputError(file, join(path, key), f"duplicate key ({where}); YAML would "
                                 "silently keep only the last")  # fmt: skip
            first[key] = at
            _check_duplicates(value_node, file, join(path, key), seen)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _check_duplicates(item, file, join(path, i), seen)


def _where(at: tuple[int, int], first: tuple[int, int]) -> str:
    """'line 7, first at line 5'; with the columns where both are on one line (a flow mapping
    such as ``{m: 1, m: 2}``)."""
    if at[0] != first[0]:
        return f"line {at[0]}, first at line {first[0]}"
    return f"line {at[0]}, column {at[1]}, first at column {first[1]}"
