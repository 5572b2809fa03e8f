"""Parameter studies: a YAML file names a model, overrides, a grid and one analysis.

:mod:`.schema` reads and validates a study (``load_study``) and expands its grid into cases,
:mod:`.runner` runs the cases (resumable, parallel), :mod:`.options` checks mappings against
frozen dataclasses. Re-exports are lazy so importing this package stays cheap.
"""

from __future__ import annotations

__all__ = ["Case", "Study", "load_study", "run_study", "from_mapping"]

_WHERE = {
    "Case": "schema",
    "Study": "schema",
    "load_study": "schema",
    "run_study": "runner",
    "from_mapping": "options",
}


def __getattr__(name: str):
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(name)
