"""The progress bar (rotordesign/progress.py) on a terminal and in logs."""

from __future__ import annotations

import io

from rotordesign.progress import progress


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_loop_stopped_early_ends_the_redrawn_line(monkeypatch):
    """On a terminal the bar is redrawn in place with '\\r'; a loop that stops before its total
    (a sweep stopped at its ε limit) left the cursor on the bar's line, so the next message was
    glued to it. Reference: the characters written."""
    term = _Terminal()
    monkeypatch.setattr("sys.stderr", term)
    for i in progress(range(10), label="sweep"):
        if i == 3:
            break
    out = term.getvalue()
    assert out.count("\r") == 3 and out.endswith("\n") and out.count("\n") == 1  # 3 drawn
    term = _Terminal()
    monkeypatch.setattr("sys.stderr", term)
    list(progress(range(5), label="all"))
    assert (
        term.getvalue().endswith("5/5  " + term.getvalue().split("5/5  ")[1])
        and term.getvalue().count("\n") == 1
    )


def test_logs_get_about_ten_lines(monkeypatch):
    log = io.StringIO()  # not a terminal
    monkeypatch.setattr("sys.stderr", log)
    list(progress(range(200), label="cases"))
    lines = log.getvalue().splitlines()
    assert 10 <= len(lines) <= 11 and lines[-1].startswith("cases [" + "#" * 24 + "] 200/200")
