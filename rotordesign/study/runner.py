"""Run a study's cases: resumable, parallel, and losing no finished case when killed.

Layout under ``<out_root>/<study>/``: ``cases/<case_id>/`` (the analysis' CSV/figures plus
``case.json``), ``manifest.json``, and whatever the analysis' ``combine`` draws. Each case is
written into ``cases/.tmp-*`` and moved into place with one ``os.replace``, so a case directory
either holds a complete result or does not exist; a rerun skips cases whose ``case.json`` says
``done`` (or ``stopped``: a partial result ended at a model-validity limit, which rerunning
would only repeat) with the same inputs (fingerprint) and retries failed ones.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import shutil
import signal
import time
import traceback
import uuid
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from rotordesign.analyses.base import VALIDITY_LIMIT
from rotordesign.model.config import RotorModel
from rotordesign.study import summary
from rotordesign.study.manifest import to_json, write_json, write_manifest
from rotordesign.study.report import CaseOutcome, StudyReport
from rotordesign.study.schema import Case, Study, options_dict, resolve_analysis

FINISHED = ("done", "stopped")  # a result on disk, not recomputed by a rerun


@dataclass(frozen=True)
class _Task:
    """Everything a worker process needs for one case (picklable)."""

    analysis_type: str
    options: Any
    case_id: str
    values: dict[str, Any]
    model: RotorModel
    cases_dir: Path
    figures: bool
    nodes: tuple[str, ...]
    fingerprint: str
    run_id: str = ""  # of the run_study call, written to case.json: whose result a record is


def fingerprint(study: Study, case: Case) -> str:
    """Hash of what determines a case's files: analysis, options, the case's model and the output
    nodes. Figures are recorded in case.json instead (a case with figures serves a run without).
    Not the code version: rerun with ``rerun=True`` after changing the code (results kept in a
    repository would otherwise all go stale on every commit)."""
    data = {
        "analysis": study.analysis_type,
        "options": options_dict(case.options),
        "model": asdict(replace(case.model, source="")),
        "nodes": list(study.outputs.nodes),
    }
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=repr).encode()).hexdigest()


def run_study(
    study: Study,
    out_root: str | Path = "results",
    jobs: int | None = None,
    figures: bool = True,
    scheduler: str | None = None,
    echo: Callable[[str], None] = print,
    rerun: bool = False,
) -> StudyReport:
    """Run every unfinished case of ``study``; return what happened to each.

    ``jobs``: worker processes (default: one per CPU, serial when one case is left);
    ``scheduler``: address of a Dask distributed scheduler (needs ``dask[distributed]`` and a
    file system shared with the workers). ``figures=False`` overrides the study's outputs.
    ``rerun=True`` recomputes finished cases too; each old result stays until its new one has
    been written, so an interrupted rerun still loses nothing. A second run of the same study
    into the same ``out_root`` while this one runs is refused (:class:`InputError`).
    SIGTERM (``timeout``, a batch scheduler's stop) ends the run as Ctrl-C does: the finished
    cases are kept, manifest.json and summary.csv written, KeyboardInterrupt raised.
    """
    out_dir = Path(out_root) / study.name
    cases_dir = results_folder(out_root, study.name)
    lock = _lock(out_dir)  # held until we return: temporaries found now are stale, not another's
    previous = _sigterm_interrupts()
    try:
        return _run_locked(study, out_dir, cases_dir, jobs, figures, scheduler, echo, rerun)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        os.close(lock)  # releases the lock; the file stays (removing it would race a new run)


def _sigterm_interrupts():
    """Make SIGTERM raise KeyboardInterrupt here (the main thread only can set handlers);
    returns the handler it replaced, or None where it set none."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    return signal.signal(signal.SIGTERM, interrupt)


def _complete_manifest(out_dir: Path) -> bool:
    """Whether ``out_dir`` has the manifest of a run that left no case pending. A run that
    computed nothing (every case finished earlier, same inputs) keeps it: it describes the run
    that made these results (and results kept in a repository stay unchanged)."""
    try:
        old = json.loads((out_dir / "manifest.json").read_text())
    except (OSError, ValueError):
        return False
    return isinstance(old, dict) and old.get("pending") == [] and old.get("status") != "interrupted"


def results_folder(out_root: str | Path, study: str) -> Path:
    """``out_root/<study>/cases``, created, as an absolute path (workers may run elsewhere, as
    with Dask); :class:`InputError` naming ``out_root`` if it cannot be (a file, read-only)."""
    from rotordesign.errors import InputError

    cases_dir = (Path(out_root) / study / "cases").resolve()
    try:
        cases_dir.mkdir(parents=True, exist_ok=True)
        probe = cases_dir / f".probe-{os.getpid()}"
        probe.touch()
        probe.unlink()
    except OSError as e:
        blocker = _existing_file_on(cases_dir)
        why = f"{blocker} is a file, not a folder" if blocker else (e.strerror or str(e))
        raise InputError(str(out_root), "", f"cannot write results here: {why}") from None
    return cases_dir


def _existing_file_on(path: Path) -> Path | None:
    for parent in (path, *path.parents):
        if parent.exists():
            return parent if not parent.is_dir() else None
    return None


def _run_locked(study, out_dir, cases_dir, jobs, figures, scheduler, echo, rerun) -> StudyReport:
    start = time.perf_counter()
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    run_id = uuid.uuid4().hex
    _remove_temporaries(cases_dir)
    figures = figures and study.outputs.figures
    done: dict[str, CaseOutcome] = {}
    tasks: list[_Task] = []
    for case in study.cases:
        fp = fingerprint(study, case)
        record = read_case(cases_dir / case.case_id) or {}
        status = record.get("status")
        finished = status in FINISHED and record.get("fingerprint") == fp
        finished &= record.get("figures", True) or not figures  # figures wanted but not drawn
        if finished and not rerun:  # a stopped case keeps its state: the run is still partial
            reason = record.get("reason", "") if status == "stopped" else ""
            shown = "skipped" if status == "done" else status
            done[case.case_id] = CaseOutcome(case.case_id, case.values, shown, reason, 0.0)
            tail = f": {reason}" if reason else ""
            echo(f"{study.name} {case.case_id}: {shown} (finished earlier){tail}")
            continue
        tasks.append(
            _Task(
                study.analysis_type,
                case.options,
                case.case_id,
                case.values,
                case.model,
                cases_dir,
                figures,
                study.outputs.nodes,
                fp,
                run_id,
            )
        )
    interrupted, executor, results = False, "serial", iter(())
    try:
        if scheduler:
            executor, results = "dask", _dask(tasks, scheduler)
        elif len(tasks) > 1 and (jobs or os.cpu_count() or 1) > 1:
            n = min(jobs or os.cpu_count() or 1, len(tasks))
            executor, results = f"processes({n})", _processes(tasks, n)
        else:
            results = map(run_case, tasks)
        for i, outcome in enumerate(results, 1):
            done[outcome.case_id] = outcome
            tail = f": {outcome.reason}" if outcome.reason else ""
            echo(
                f"{study.name} [{i}/{len(tasks)}] {outcome.case_id}: {outcome.status} "
                f"in {outcome.time_s:.2f} s{tail}"
            )
    except KeyboardInterrupt:
        interrupted = True
        if hasattr(results, "close"):  # Ctrl-C outside the generator: still stop the workers
            results.close()
        for task in tasks:  # saved by a worker whose result had not reached us yet
            if task.case_id not in done and (saved := saved_outcome(task)) is not None:
                done[task.case_id] = saved
        _remove_temporaries(cases_dir)
        echo(f"{study.name}: interrupted; {len(done)} finished cases are kept, rerun to resume")
    outcomes = tuple(done[c.case_id] for c in study.cases if c.case_id in done)
    combined, combine_error = _combine(study, cases_dir, out_dir) if not interrupted else ({}, "")
    report = StudyReport(
        study.name, out_dir, outcomes, time.perf_counter() - start, combine_error, interrupted
    )
    errors = []  # the cases are safe on disk whatever happens here; the run still says so
    try:
        if tasks or interrupted or not _complete_manifest(out_dir):
            write_manifest(study, report, out_dir, started, executor, combined)
    except OSError as e:
        errors.append(f"could not write manifest.json: {e}")
    try:
        summary.summarise(study, cases_dir, out_dir, echo)  # summary.csv, one row per case
    except OSError as e:
        errors.append(f"could not write summary.csv: {e}")
    if errors:
        report = replace(report, output_error="; ".join(errors))
        echo(f"{study.name}: {report.output_error}")
    if interrupted:
        raise KeyboardInterrupt
    return report


def run_case(task: _Task) -> CaseOutcome:
    """Run one case in a temporary directory, then move it into ``cases/<case_id>``."""
    from rotordesign.analyses.base import AnalysisContext

    tmp = task.cases_dir / f".tmp-{task.case_id}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    t0, status, reason, summary, tb = time.perf_counter(), "done", "", None, ""
    try:
        tmp.mkdir(parents=True)
    except OSError as e:  # disk full, permissions, ...: this case failed, the study goes on
        return CaseOutcome(task.case_id, task.values, "failed", f"could not create the case "
                           f"folder: {type(e).__name__}: {e}")  # fmt: skip
    try:
        module = resolve_analysis(task.analysis_type)
        ctx = AnalysisContext(
            model=task.model,
            out_dir=tmp,
            progress=lambda msg: print(f"  [{task.case_id}] {msg}", flush=True),
            figures=task.figures,
            nodes=task.nodes,
        )
        summary = json.loads(json.dumps(module.run(ctx, task.options), default=to_json))
        if isinstance(summary, dict) and summary.get(VALIDITY_LIMIT):
            status, reason = "stopped", str(summary[VALIDITY_LIMIT])
    except Exception as e:  # a failed case is recorded, and the study goes on
        status, reason, tb = "failed", f"{type(e).__name__}: {e}", traceback.format_exc()
    elapsed = time.perf_counter() - t0
    record = {
        "case_id": task.case_id,
        "values": task.values,
        "status": status,
        "reason": reason,
        "summary": summary,
        "time_s": elapsed,
        "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "fingerprint": task.fingerprint,
        "run_id": task.run_id,
        "figures": task.figures,
        "traceback": tb,
    }
    try:
        _commit(task, tmp, record)
    except OSError as e:  # disk full, permissions, ...: this case failed, the study goes on
        shutil.rmtree(tmp, ignore_errors=True)
        status, reason = "failed", f"could not save the case: {type(e).__name__}: {e}"
    return CaseOutcome(task.case_id, task.values, status, reason, elapsed)


def _commit(task: _Task, tmp: Path, record: dict[str, Any]) -> None:
    """Write case.json into ``tmp`` and move ``tmp`` to ``cases/<case_id>`` in one step."""
    write_json(tmp / "case.json", record)
    final = task.cases_dir / task.case_id
    old = task.cases_dir / f".old-{task.case_id}"
    if final.exists():  # an earlier result (failed, stale, or --rerun): set aside, not deleted,
        os.replace(final, old)  # until the new one is in place (restored if killed in between)
    try:
        os.replace(tmp, final)
    except OSError:
        if old.exists() and not final.exists():
            os.replace(old, final)  # the earlier result stays where it was
        raise
    _fsync_dir(task.cases_dir)
    shutil.rmtree(old, ignore_errors=True)


def read_case(case_dir: Path) -> dict[str, Any] | None:
    try:
        return json.loads((case_dir / "case.json").read_text())
    except (OSError, ValueError):
        return None


def _combine(study: Study, cases_dir: Path, out_dir: Path) -> tuple[dict, str]:
    module = resolve_analysis(study.analysis_type, str(study.source))
    if not hasattr(module, "combine"):
        return {}, ""
    finished = []
    for case in study.cases:
        record = read_case(cases_dir / case.case_id)
        if record and record.get("status") in FINISHED:
            finished.append((case.values, record["summary"], cases_dir / case.case_id))
    try:
        return json.loads(json.dumps(module.combine(finished, out_dir), default=to_json)), ""
    except Exception as e:
        return {}, f"combine: {type(e).__name__}: {e}"


def _processes(tasks: list[_Task], n: int) -> Iterator[CaseOutcome]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    # spawn: no fork of a process holding BLAS/CasADi threads; workers ignore SIGINT so that
    # Ctrl-C reaches only this process, which then stops them.
    pool = ProcessPoolExecutor(n, multiprocessing.get_context("spawn"), initializer=_ignore_sigint)
    try:
        futures = {pool.submit(run_case, t): t for t in tasks}
        for future in as_completed(futures):
            try:
                yield future.result()
            except BrokenProcessPool as e:  # a worker died (segfault, out of memory): record it
                yield outcome_after_crash(futures[future], f"worker process died: {e}")
    except BaseException:
        for process in list((pool._processes or {}).values()):  # no public way to stop them
            process.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def outcome_after_crash(task: _Task, reason: str) -> CaseOutcome:
    """The outcome of a case whose future broke with the pool: what this run saved on disk if
    it got that far (the pool breaks every pending future, finished ones too), else failed."""
    saved = saved_outcome(task)
    return saved if saved is not None else CaseOutcome(task.case_id, task.values, "failed", reason)


def saved_outcome(task: _Task) -> CaseOutcome | None:
    """The outcome recorded on disk for ``task`` by this very run (its run_id), or None."""
    record = read_case(task.cases_dir / task.case_id)
    if not (record and task.run_id and record.get("run_id") == task.run_id):
        return None
    status, reason = record.get("status", "failed"), record.get("reason", "")
    return CaseOutcome(task.case_id, task.values, status, reason, record.get("time_s", 0.0))


def _lock(out_dir: Path) -> int:
    """An exclusive lock on ``out_dir/.lock`` (a file descriptor), or InputError naming the
    process that holds it."""
    from rotordesign.errors import InputError

    fd = os.open(out_dir / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as e:
        pid = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
        os.close(fd)
        if e.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            raise
        raise InputError(str(out_dir), "", f"is being written by another run (pid {pid})") from None
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return fd


def _dask(tasks: list[_Task], scheduler: str) -> Iterator[CaseOutcome]:
    from rotordesign.errors import InputError

    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise InputError(
            "--scheduler", scheduler, "needs dask.distributed: pip install 'dask[distributed]'"
        ) from None

    try:
        client = Client(scheduler, timeout="10s")
    except OSError as e:  # unreachable address: a usage error, said in one line
        raise InputError(
            "--scheduler", scheduler, f"cannot connect to a Dask scheduler: {e}"
        ) from None

    def results() -> Iterator[CaseOutcome]:
        with client:
            for future in as_completed(client.map(run_case, tasks, pure=False)):
                yield future.result()

    return results()


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _remove_temporaries(cases_dir: Path) -> None:
    for tmp in cases_dir.glob(".tmp-*"):
        shutil.rmtree(tmp, ignore_errors=True)
    for old in cases_dir.glob(".old-*"):  # a run killed while swapping in a new result
        final = cases_dir / old.name.removeprefix(".old-")
        if final.exists():
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(old, final)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
