"""Documentation that is generated from the code stays equal to the code."""

from pathlib import Path

from rotordesign.analyses.catalogue import catalogue

ROOT = Path(__file__).parents[1]


def test_analyses_catalogue_is_current():
    """docs/analyses.md lists every analysis' Options (regenerate it with
    `python -m rotordesign.analyses.catalogue > docs/analyses.md`)."""
    assert (ROOT / "docs" / "analyses.md").read_text() == catalogue()
