"""The study runner: every case written once and atomically, reruns skip finished cases, a killed
run loses no finished case, parallel equals serial, failures are recorded and do not stop a study.

Reference: tests/_fake_analysis.py, whose summary is the closed form deflection = g Σm / Σk_b,
so each case's result is known exactly; "identical" compares the JSON and CSV files byte for byte.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rotordesign.errors import InputError
from rotordesign.study.report import format_report
from rotordesign.study.runner import run_study
from rotordesign.study.schema import load_study

TESTS = Path(__file__).parent
GOOD = TESTS / "data" / "good"
G = 9.81


@pytest.fixture(autouse=True)
def _fake_analysis_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(TESTS))


def write_study(tmp_path: Path, analysis: str = "", n: int = 6) -> Path:
    """A study of n cases over the left support stiffness, next to a copy of small_rotor.yaml."""
    (tmp_path / "small_rotor.yaml").write_text((GOOD / "small_rotor.yaml").read_text())
    values = ", ".join(f"{(i + 1) * 1e6:.1f}" for i in range(n))
    text = (
        "study: kb\nmodel: small_rotor.yaml\n"
        f"grid: {{product: {{supports.left.k_b: [{values}]}}}}\n"
        f"analysis: {{type: 'python:_fake_analysis'{analysis}}}\n"
    )
    (tmp_path / "study.yaml").write_text(text)
    return tmp_path / "study.yaml"


def case_records(out: Path) -> dict[str, dict]:
    """The finished cases: a case is finished once its folder is in place. A worker writes
    case.json into ``.tmp-*`` before the move, and pathlib's ``*`` matches such hidden names, so
    they are left out (counting one made the kill test race the move)."""
    cases = (out / "kb" / "cases").glob("*/case.json")
    return {
        p.parent.name: json.loads(p.read_text())
        for p in cases
        if not p.parent.name.startswith(".tmp-")
    }


def quiet(_line: str) -> None:
    pass


def test_serial_run_writes_every_case_and_manifest(tmp_path):
    study = load_study(write_study(tmp_path))
    report = run_study(study, tmp_path / "results", jobs=1, echo=quiet)
    assert report.ok and report.count("done") == 6
    records = case_records(tmp_path / "results")
    assert set(records) == {c.case_id for c in study.cases}
    for case in study.cases:
        rec = records[case.case_id]
        k = case.values["supports.left.k_b"] + 1.0e6  # + the right support
        assert rec["status"] == "done" and rec["values"] == case.values
        assert rec["summary"]["deflection"] == pytest.approx(G * 12.3 / k, rel=1e-15)
        assert (tmp_path / "results/kb/cases" / case.case_id / "result.csv").is_file()
    manifest = json.loads((tmp_path / "results/kb/manifest.json").read_text())
    assert manifest["counts"] == {"done": 6, "stopped": 0, "skipped": 0, "failed": 0}
    assert manifest["status"] == "ok" and manifest["pending"] == []
    assert set(manifest["environment"]["packages"]) >= {"casadi", "numpy", "scipy", "PyYAML"}
    assert manifest["environment"]["packages"]["numpy"]  # a version string
    assert manifest["inputs"]["study"]["study"] == "kb"
    assert manifest["model"]["name"] == "small_rotor"
    assert manifest["combine"]["summary"] == {"n": 6}  # the analysis' combine() ran
    assert len(json.loads((tmp_path / "results/kb/combined.json").read_text())) == 6
    assert "6 done, 0 skipped, 0 failed" in format_report(report)


def test_rerun_skips_finished_cases_and_reruns_stale_ones(tmp_path):
    path = write_study(tmp_path, n=3)
    run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    before = {k: v["finished"] + str(v["time_s"]) for k, v in case_records(tmp_path / "r").items()}
    manifest = (tmp_path / "r/kb/manifest.json").read_bytes()
    again = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    assert again.count("skipped") == 3 and again.count("done") == 0
    after = {k: v["finished"] + str(v["time_s"]) for k, v in case_records(tmp_path / "r").items()}
    assert after == before  # untouched
    # a run that computed nothing keeps the manifest of the run that made the results
    assert (tmp_path / "r/kb/manifest.json").read_bytes() == manifest
    # changed options change every case's fingerprint: nothing stale is skipped
    changed = run_study(load_study(write_study(tmp_path, ", speeds_rpm: [5]", n=3)), tmp_path / "r",
                        jobs=1, echo=quiet)  # fmt: skip
    assert changed.count("done") == 3
    assert all(r["summary"]["speeds_rpm"] == [5.0] for r in case_records(tmp_path / "r").values())


def test_rerun_flag_recomputes_finished_cases(tmp_path):
    """``rerun=True`` recomputes done cases (records of the new run), with the same result."""
    path = write_study(tmp_path, n=2)
    run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    before = case_records(tmp_path / "r")
    again = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet, rerun=True)
    assert again.count("done") == 2 and again.count("skipped") == 0
    after = case_records(tmp_path / "r")
    for k, rec in after.items():
        assert rec["run_id"] != before[k]["run_id"]  # written by the second run
        assert rec["summary"]["deflection"] == before[k]["summary"]["deflection"]
    assert not list((tmp_path / "r/kb/cases").glob(".old-*"))  # old results cleaned up


def test_a_result_set_aside_by_a_killed_swap_is_restored(tmp_path):
    """A run killed between setting an old result aside (.old-<id>) and moving the new one in
    must not lose the old one: the next run restores it and skips the case."""
    path = write_study(tmp_path, n=2)
    run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    cases = tmp_path / "r/kb/cases"
    victim = sorted(p for p in cases.iterdir() if not p.name.startswith("."))[0]
    victim.rename(cases / f".old-{victim.name}")  # the state a kill would leave
    again = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    assert again.count("skipped") == 2 and (cases / victim.name / "case.json").is_file()


def test_failed_cases_are_recorded_and_the_study_goes_on(tmp_path):
    """Cases with Σk_b > 4.5e6 (left k_b ≥ 4e6) raise; the other three finish."""
    study = load_study(write_study(tmp_path, ", fail_above_kb: 4.5e6"))
    report = run_study(study, tmp_path / "r", jobs=1, echo=quiet)
    assert (report.count("done"), report.count("failed"), report.ok) == (3, 3, False)
    failed = [o for o in report.outcomes if o.status == "failed"]
    assert all("RuntimeError: k_b sum" in o.reason for o in failed)
    rec = case_records(tmp_path / "r")[failed[0].case_id]
    assert rec["status"] == "failed" and "Traceback" in rec["traceback"]
    rerun = run_study(load_study(study.source), tmp_path / "r", jobs=1, echo=quiet)
    assert (rerun.count("skipped"), rerun.count("failed")) == (3, 3)  # failed ones are retried
    manifest = json.loads((tmp_path / "r/kb/manifest.json").read_text())
    assert manifest["status"] == "failed" and manifest["counts"]["failed"] == 3


def test_parallel_equals_serial(tmp_path):
    study = load_study(write_study(tmp_path))
    run_study(study, tmp_path / "serial", jobs=1, echo=quiet)
    report = run_study(study, tmp_path / "parallel", jobs=2, echo=quiet)
    assert report.ok and report.count("done") == 6
    serial, parallel = case_records(tmp_path / "serial"), case_records(tmp_path / "parallel")
    for case_id, rec in serial.items():
        assert parallel[case_id]["summary"] == rec["summary"]
        name = f"cases/{case_id}/result.csv"
        assert (tmp_path / "parallel/kb" / name).read_bytes() == (
            tmp_path / "serial/kb" / name
        ).read_bytes()


def test_dask_missing_is_a_clear_input_error(tmp_path):
    if _importable("dask.distributed"):  # not a dependency; when installed this path differs
        pytest.skip("dask is installed")
    study = load_study(write_study(tmp_path, n=2))
    with pytest.raises(InputError, match="needs dask.distributed"):
        run_study(study, tmp_path / "r", scheduler="tcp://127.0.0.1:8786", echo=quiet)


def _importable(name: str) -> bool:
    import importlib.util

    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:
        return False


def _start(study: Path, out: Path, jobs: int) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(TESTS), str(TESTS.parent)]))
    cmd = [sys.executable, "-m", "rotordesign.cli", "run", str(study), "--out", str(out)]
    return subprocess.Popen(cmd + ["--jobs", str(jobs)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip


def _wait_for_cases(out: Path, n: int, proc: subprocess.Popen, timeout: float = 120) -> None:
    end = time.monotonic() + timeout
    while len(case_records(out)) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < end, "runner hung"  # a hang guard, not a timing check
        time.sleep(0.02)


@pytest.mark.parametrize(
    ("sig", "jobs"),
    [
        (signal.SIGKILL, 1),
        (signal.SIGINT, 1),
        (signal.SIGINT, 2),
        (signal.SIGTERM, 1),
        (signal.SIGTERM, 2),
    ],  # fmt: skip
)
def test_killed_run_keeps_finished_cases(tmp_path, sig, jobs):
    """Kill the runner after two cases; every finished case survives intact and is skipped;
    after Ctrl-C or SIGTERM the manifest says which cases are pending.
    Cases 3-6 wait for a gate file that opens only after the kill, so exactly two have finished
    whatever the machine's load (no race between the kill and the cases)."""
    gate = tmp_path / "gate"
    study = write_study(tmp_path, f", wait_above_kb: 3.5e6, gate: '{gate}'", n=6)
    proc = _start(study, tmp_path / "r", jobs)
    _wait_for_cases(tmp_path / "r", 2, proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    kept = case_records(tmp_path / "r")
    assert len(kept) == 2, err
    assert all(rec["status"] == "done" for rec in kept.values())
    if sig in (signal.SIGINT, signal.SIGTERM):  # SIGTERM (timeout, a scheduler) as Ctrl-C
        assert proc.returncode == 130, err
        assert "interrupted" in err
        manifest = json.loads((tmp_path / "r/kb/manifest.json").read_text())
        assert manifest["status"] == "interrupted" and len(manifest["pending"]) == 4
        rows = (tmp_path / "r/kb/summary.csv").read_text().splitlines()[1:]
        assert sum(",done," in r for r in rows) == 2  # the finished cases' rows, the rest not run
        assert not list((tmp_path / "r/kb/cases").glob(".tmp-*"))
    else:
        assert proc.returncode == -signal.SIGKILL
    gate.touch()
    rerun = run_study(load_study(study), tmp_path / "r", jobs=1, echo=quiet)
    assert rerun.count("skipped") == 2 and rerun.count("done") == 4
    for case_id, rec in kept.items():
        assert case_records(tmp_path / "r")[case_id]["finished"] == rec["finished"]


def test_dask_local_cluster_equals_serial(tmp_path):
    """The Dask path on a loopback LocalCluster gives the serial results (skipped without dask)."""
    distributed = pytest.importorskip("dask.distributed")
    study = load_study(write_study(tmp_path, n=4))
    run_study(study, tmp_path / "serial", jobs=1, echo=quiet)
    with distributed.LocalCluster(
        n_workers=2, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        report = run_study(
            study, tmp_path / "dask", scheduler=cluster.scheduler_address, echo=quiet
        )
    assert report.ok and report.count("done") == 4
    serial, dask = case_records(tmp_path / "serial"), case_records(tmp_path / "dask")
    assert {k: v["summary"] for k, v in dask.items()} == {
        k: v["summary"] for k, v in serial.items()
    }


def test_a_dying_worker_is_a_failed_case_not_a_crash(tmp_path):
    """os._exit in a worker breaks the pool: its cases are recorded failed, the run finishes.
    Which other cases were still pending depends on timing; the report must agree with case.json
    on disk either way (a case saved before the pool broke is done), so the rerun skips exactly
    the done ones."""
    study = load_study(write_study(tmp_path, ", crash_above_kb: 6.5e6", n=6))
    report = run_study(study, tmp_path / "r", jobs=2, echo=quiet)
    assert report.count("failed") >= 1 and not report.ok
    assert all("worker process died" in o.reason for o in report.outcomes if o.status == "failed")
    on_disk = {k: r["status"] for k, r in case_records(tmp_path / "r").items()}
    for o in report.outcomes:
        assert on_disk.get(o.case_id, "failed") == o.status, (o, on_disk)
    assert json.loads((tmp_path / "r/kb/manifest.json").read_text())["status"] == "failed"
    rerun = run_study(load_study(study.source), tmp_path / "r", jobs=2, echo=quiet)
    assert rerun.count("skipped") == report.count("done")


def test_a_second_run_of_the_same_study_is_refused_while_the_first_runs(tmp_path):
    """Reference: the pid of the running process. The second run exits before touching the
    first one's in-progress case (cases/.tmp-*), which waits for a gate file until the second
    run has been refused; after the first ends, a run proceeds."""
    gate = tmp_path / "gate"
    path = write_study(tmp_path, f", wait_above_kb: 0, gate: '{gate}'", n=3)
    proc = _start(path, tmp_path / "r", 1)
    end = time.monotonic() + 120  # a hang guard only: the gate, not a clock, orders the runs
    while not list((tmp_path / "r/kb/cases").glob(".tmp-*")):  # the first case is running
        assert proc.poll() is None and time.monotonic() < end, proc.communicate()
        time.sleep(0.01)
    with pytest.raises(
        InputError, match=rf"kb: is being written by another run \(pid {proc.pid}\)"
    ):
        run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    second = subprocess.run(
        [sys.executable, "-m", "rotordesign.cli", "run", str(path), "--out", str(tmp_path / "r")],
        capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(TESTS), str(TESTS.parent)])), timeout=60,
    )  # fmt: skip
    assert proc.poll() is None  # held at the gate
    assert second.returncode == 2, second.stderr
    assert f"is being written by another run (pid {proc.pid})" in second.stderr
    assert second.stderr.count("\n") == 1
    gate.touch()
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    records = case_records(tmp_path / "r")
    assert len(records) == 3 and all(r["status"] == "done" for r in records.values())
    again = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)  # lock released
    assert again.count("skipped") == 3


def test_the_lock_is_held_only_while_running(tmp_path):
    """Held by this test (as another process would): refused, and a stale-looking temporary is
    left alone; released: the run proceeds and removes the temporary."""
    import fcntl

    path = write_study(tmp_path, n=2)
    (tmp_path / "r/kb/cases/.tmp-x-1-abc").mkdir(parents=True)
    with open(tmp_path / "r/kb/.lock", "w") as fh:
        fh.write("4242\n")
        fh.flush()
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(InputError, match=r"another run \(pid 4242\)"):
            run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
        assert (tmp_path / "r/kb/cases/.tmp-x-1-abc").is_dir()
    assert run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet).count("done") == 2
    assert not list((tmp_path / "r/kb/cases").glob(".tmp-*"))


def test_output_nodes_and_figures_make_a_case_stale(tmp_path):
    """Changing outputs.nodes recomputes every case; a case drawn without figures is recomputed
    when figures are wanted, but one with figures serves a run without."""
    path = write_study(tmp_path, n=2)
    run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet, figures=False)
    with_figures = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    assert with_figures.count("done") == 2
    without = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet, figures=False)
    assert without.count("skipped") == 2
    path.write_text(path.read_text() + "outputs: {nodes: [disk]}\n")
    assert run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet).count("done") == 2
    assert run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet).count("skipped") == 2


def test_a_broken_pool_reports_what_the_disk_says(tmp_path):
    """A case that this run saved before the pool broke is done, not "worker process died";
    a record left by an earlier run, or none, is a failed case (reference: case.json)."""
    from rotordesign.study import runner

    study = load_study(write_study(tmp_path, n=2))
    run_study(study, tmp_path / "r", jobs=1, echo=quiet)
    saved = case_records(tmp_path / "r")
    case = study.cases[0]
    task = runner._Task(study.analysis_type, case.options, case.case_id, case.values, case.model,
                        (tmp_path / "r/kb/cases").resolve(), True, (), "fp",
                        saved[case.case_id]["run_id"])  # fmt: skip
    outcome = runner.outcome_after_crash(task, "worker process died: x")
    assert (outcome.status, outcome.reason) == ("done", "")
    assert outcome.time_s == saved[case.case_id]["time_s"]
    other_run = runner.outcome_after_crash(replace(task, run_id="other"), "worker process died")
    assert (other_run.status, other_run.reason) == ("failed", "worker process died")
    missing = runner.outcome_after_crash(replace(task, case_id="nosuch"), "worker process died")
    assert missing.status == "failed"


def test_a_case_that_cannot_be_saved_fails_and_the_study_goes_on(tmp_path, monkeypatch):
    """An OSError writing case.json fails that case (reason recorded), the others finish and the
    manifest is written; a failed move keeps the earlier result in place."""
    from rotordesign.study import runner

    path = write_study(tmp_path, n=3)
    study = load_study(path)
    victim = study.cases[1].case_id
    real_write = runner.write_json

    def full_disk(file, data):
        if file.parent.name.startswith(f".tmp-{victim}-"):
            raise OSError(28, "No space left on device")
        real_write(file, data)

    monkeypatch.setattr(runner, "write_json", full_disk)
    report = run_study(study, tmp_path / "r", jobs=1, echo=quiet)
    assert (report.count("done"), report.count("failed")) == (2, 1)
    (failed,) = [o for o in report.outcomes if o.status == "failed"]
    assert failed.case_id == victim and "could not save the case: OSError" in failed.reason
    assert "No space left" in failed.reason
    manifest = json.loads((tmp_path / "r/kb/manifest.json").read_text())
    assert manifest["status"] == "failed" and manifest["counts"]["failed"] == 1
    assert not list((tmp_path / "r/kb/cases").glob(".tmp-*"))
    monkeypatch.setattr(runner, "write_json", real_write)
    before = case_records(tmp_path / "r")
    real_replace = os.replace

    def no_move(src, dst):
        if Path(src).name.startswith(".tmp-"):
            raise PermissionError(13, "Permission denied")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", no_move)
    rerun = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet, rerun=True)
    monkeypatch.setattr(os, "replace", real_replace)
    assert rerun.count("failed") == 3
    assert all("PermissionError" in o.reason for o in rerun.outcomes)
    assert case_records(tmp_path / "r") == before  # every earlier result is where it was
    assert not list((tmp_path / "r/kb/cases").glob(".old-*"))


def test_a_case_saved_just_before_an_interrupt_is_reported_done(tmp_path, monkeypatch):
    """Ctrl-C between a worker saving its case and the runner receiving the result: the case is
    on disk (and skipped by the rerun), so the manifest must count it done, not pending.
    Reference: case.json of this run (its run_id)."""
    from rotordesign.study import runner

    study = load_study(write_study(tmp_path, n=4))
    real_commit = runner._commit

    def commit_then_interrupt(task, tmp, record):
        real_commit(task, tmp, record)
        if task.case_id == study.cases[1].case_id:
            raise KeyboardInterrupt

    monkeypatch.setattr(runner, "_commit", commit_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        run_study(study, tmp_path / "r", jobs=1, echo=quiet)
    manifest = json.loads((tmp_path / "r/kb/manifest.json").read_text())
    assert manifest["counts"]["done"] == 2
    assert manifest["pending"] == [c.case_id for c in study.cases[2:]]


def test_a_branch_stopped_at_the_eps_limit_is_stopped_not_done(tmp_path, capsys):
    """Issue 13 item 3: an HB branch ended by the ε limit was a `done` case, exit 0, no reason in
    the table. Now the case is `stopped` with the reason (table, case.json, manifest), the run
    exits 1 as docs/yaml.md says for a validity limit, a rerun keeps that state without
    recomputing, and the figure marks the end. Reference: the small rotor's branch with an SFD
    at `left` reaches ε = 0.5 near 1824 rpm (tests/test_hb_jeffcott.py)."""
    from rotordesign.cli import main
    from rotordesign.hb.frc import read_csv
    from rotordesign.plots.branches import plot_frc

    (tmp_path / "small_rotor.yaml").write_text((GOOD / "small_rotor.yaml").read_text())
    (tmp_path / "study.yaml").write_text(
        "study: eps\nmodel: small_rotor.yaml\n"
        "overrides: {supports.left.sfd: {mu: 0.03, R: 0.025, L: 0.005, C: 5.0e-5}}\n"
        "analysis: {type: hb, speed_range_rpm: [1500, 3500], n_harmonics: 1,"
        " stability: none, eps_limit: 0.5}\noutputs: {nodes: [left], figures: false}\n"
    )
    code = main(["run", str(tmp_path / "study.yaml"), "--out", str(tmp_path / "r")])
    out = capsys.readouterr().out
    assert code == 1, out
    assert "0 done, 1 stopped at a validity limit, 0 skipped, 0 failed" in out
    (row,) = [line for line in out.splitlines() if line.startswith("  base")]
    assert "stopped" in row and "ε = 0.5" in row and "the branch ends at" in row
    record = json.loads((tmp_path / "r/eps/cases/base/case.json").read_text())
    assert record["status"] == "stopped" and record["reason"] == record["summary"]["message"]
    manifest = json.loads((tmp_path / "r/eps/manifest.json").read_text())
    assert manifest["status"] == "stopped" and manifest["counts"]["stopped"] == 1
    again = run_study(load_study(tmp_path / "study.yaml"), tmp_path / "r", echo=quiet)
    (o,) = again.outcomes
    assert (o.status, o.time_s, o.reason) == ("stopped", 0.0, record["reason"]) and not again.ok
    frc = replace(read_csv(tmp_path / "r/eps/cases/base/hb_frc.csv"), status="STOPPED")
    ax = plot_frc(frc).axes[0]
    assert "stopped at the ε limit" in ax.get_legend_handles_labels()[1]
    ends = [line for line in ax.lines if line.get_marker() == "s" and len(line.get_xdata())]
    assert [line.get_xdata()[0] for line in ends] == [pytest.approx(frc.speeds[-1] * 30 / np.pi)]


def test_fault_injection_loses_nothing_finished_and_says_what_failed(tmp_path, monkeypatch):
    """One serial run under these faults: a case raising, a case whose output hits a full disk
    (ENOSPC, simulated), a case whose folder cannot be created, and then manifest.json and
    summary.csv not written for lack of space. Every other case is finished and kept, the
    summary table names each failure and its reason, and a rerun without the faults skips
    exactly the finished cases. Reference: the closed-form deflections of _fake_analysis.py."""
    import errno

    from rotordesign.study import manifest, summary

    path = write_study(tmp_path, ", fail_above_kb: 6.5e6, disk_full_above_kb: 5.5e6", n=6)
    study = load_study(path)
    cases = [c.case_id for c in study.cases]  # Σk_b = 2e6 … 7e6
    no_folder = cases[1]
    real_mkdir, real_write = Path.mkdir, manifest.write_json

    def mkdir(self, *args, **kwargs):
        if self.name.startswith(f".tmp-{no_folder}-"):
            raise OSError(errno.ENOSPC, "No space left on device", str(self))
        return real_mkdir(self, *args, **kwargs)

    def write_json(file, data):
        if file.name == "manifest.json":
            raise OSError(errno.ENOSPC, "No space left on device", str(file))
        real_write(file, data)

    def no_space(*args):
        raise OSError(errno.ENOSPC, "No space left on device", "summary.csv")

    monkeypatch.setattr(Path, "mkdir", mkdir)
    monkeypatch.setattr(manifest, "write_json", write_json)
    monkeypatch.setattr(summary, "write_csv", no_space)
    report = run_study(study, tmp_path / "r", jobs=1, echo=quiet)
    monkeypatch.undo()
    monkeypatch.syspath_prepend(str(TESTS))
    status = {o.case_id: (o.status, o.reason) for o in report.outcomes}
    assert [status[c][0] for c in cases] == ["done", "failed", "done", "done", "failed", "failed"]
    assert status[no_folder][1].startswith("could not create the case folder: OSError")
    assert "No space left on device" in status[cases[4]][1] and "result.csv" in status[cases[4]][1]
    assert status[cases[5]][1] == "RuntimeError: k_b sum 7e+06 above 6.5e+06 (test failure)"
    assert not report.ok and "could not write manifest.json: [Errno 28]" in report.output_error
    assert "could not write summary.csv: [Errno 28]" in report.output_error
    table = format_report(report)
    assert all(reason in table for _, reason in status.values())
    assert report.output_error in table
    assert not list((tmp_path / "r/kb").glob(".manifest.json*"))  # no half-written temporary
    records = case_records(tmp_path / "r")
    for case in study.cases:
        if status[case.case_id][0] == "done":
            k = case.values["supports.left.k_b"] + 1.0e6
            assert records[case.case_id]["summary"]["deflection"] == G * 12.3 / k
    # without the simulated faults: the finished cases are skipped, the failed ones retried
    # (the folder fault is gone, the raising and full-disk cases of the options fail again)
    rerun = run_study(load_study(path), tmp_path / "r", jobs=1, echo=quiet)
    assert [o.status for o in rerun.outcomes] == ["skipped", "done", "skipped", "skipped",
                                                  "failed", "failed"]  # fmt: skip
    assert json.loads((tmp_path / "r/kb/manifest.json").read_text())["counts"]["failed"] == 2
