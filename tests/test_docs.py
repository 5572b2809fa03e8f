"""Documentation that is generated from the code stays equal to the code."""

from pathlib import Path

from rotordesign.analyses.catalogue import catalogue

ROOT = Path(__file__).parents[1]


def test_analyses_catalogue_is_current():
    """docs/analyses.md lists every analysis' Options (regenerate it with
    `python -m rotordesign.analyses.catalogue > docs/analyses.md`)."""
    assert (ROOT / "docs" / "analyses.md").read_text() == catalogue()


def test_readme_scripting_example_runs(monkeypatch, capsys):
    """The README's Python example runs as printed; its critical speeds are those of
    results/paper/README.md (Table 1 reproduction, damped crossings within 1 % of the paper)."""
    text = (ROOT / "README.md").read_text()
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(ROOT)
    exec(compile(code, "README.md", "exec"), {})
    first = capsys.readouterr().out.splitlines()[0]
    speeds = [float(v) for v in first.strip("[]").split(",")]
    for ours, paper in zip(speeds, (2071.14, 3929.41, 4587.68), strict=True):
        assert abs(ours / paper - 1) < 0.01


def test_every_analysis_option_says_what_it_means():
    """A new user found docs/analyses.md listing key, type and default only; each option now
    carries its meaning from its comment in the Options class (the catalogue's meaning column),
    and an option added without one fails here."""
    import dataclasses

    from rotordesign.analyses import ANALYSES, get_analysis
    from rotordesign.analyses.catalogue import field_notes

    missing = [
        f"{name}.{f.name}"
        for name in ANALYSES
        for f in dataclasses.fields(get_analysis(name).Options)
        if not field_notes(get_analysis(name).Options).get(f.name)
    ]
    assert missing == []
