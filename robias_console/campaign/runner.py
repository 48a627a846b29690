"""The campaign on Dask distributed: every run a task, results written as they come back.

By default a :class:`distributed.LocalCluster` of worker processes (one thread each) on this
machine; with ``scheduler="tcp://HOST:PORT"`` an existing cluster (``dask scheduler`` and
``dask worker`` processes, on as many machines as you like). Each finished run is appended
to ``results.jsonl`` at once (:class:`robias_console.campaign.store.ResultsFile`), so a killed
campaign loses nothing finished, and runs already there are skipped the next time.

A worker that dies while it runs a task (a crash, a killed process) makes that run
"crashed": the local scheduler is told not to retry a task whose worker died
(``allowed-failures = 0``; runs are deterministic, a retry would die the same way); the
client keeps at most one run per worker thread in flight (and the scheduler hands each
worker one task at a time, ``worker-saturation = 1.0``), so that only the run that was
executing is blamed. Start an external scheduler with the same settings
(``DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=0``,
``DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0``) for the same behaviour there.
"""

from __future__ import annotations

import contextlib
import logging
import socket
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlsplit

from robias_console.campaign.execute import run_task
from robias_console.campaign.outcome import first_miss, met
from robias_console.campaign.plan import Run
from robias_console.campaign.store import ResultsFile, read_results

SCHEDULER_CONFIG = {
    "distributed.scheduler.allowed-failures": 0,
    "distributed.scheduler.worker-saturation": 1.0,
}
"""Dask settings of the local cluster (see the module docstring)."""


@dataclass
class Progress:
    """What the terminal shows while the campaign runs."""

    total: int
    skipped: int
    done: int = 0
    failed: int = 0
    workers: int = 0


class CampaignError(Exception):
    """The campaign cannot run (no scheduler, a results file of another spec)."""


class Interrupted(Exception):
    """Ctrl-C (or SIGTERM) during a campaign; ``results`` holds every run finished so far."""

    def __init__(self, results: list[dict], progress: Progress):
        super().__init__("interrupted")
        self.results = results
        self.progress = progress


def quiet_dask() -> None:
    """Keep Dask's own logging off the terminal (errors of runs are in the results)."""
    for name in ("distributed", "dask", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def _reachable(address: str) -> None:
    """Fail at once when nothing listens at a ``tcp://HOST:PORT`` address (instead of
    waiting for the client's timeout); other protocols are left to Dask."""
    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    if parts.scheme != "tcp" or not parts.hostname or parts.port is None:
        return
    try:
        socket.create_connection((parts.hostname, parts.port), timeout=10).close()
    except OSError as exc:
        raise CampaignError(f"cannot reach the Dask scheduler at {address}: "
                            f"{exc.strerror or exc}") from None


@contextlib.contextmanager
def dask_client(workers: int, scheduler: str | None) -> Iterator[object]:
    """A Dask client: on a new local cluster of ``workers`` processes, or on ``scheduler``.

    Raises
    ------
    CampaignError
        When the scheduler cannot be reached.
    """
    import dask
    from distributed import Client, LocalCluster

    quiet_dask()
    if scheduler is not None:
        _reachable(scheduler)
        try:
            client = Client(scheduler, timeout="15s", set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise CampaignError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") \
                from None
        try:
            yield client
        finally:
            client.close()
        return
    with dask.config.set(SCHEDULER_CONFIG):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.CRITICAL,
                               # no dashboard; its HTTP server on a free port, not 8787
                               scheduler_kwargs={"dashboard": False,
                                                 "dashboard_address": "127.0.0.1:0"})
        client = Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
            cluster.close()


def result_line(campaign: str, run: Run, answer: dict, out_dir: Path) -> dict:
    """The ``results.jsonl`` object of one finished run (writes its recording, if any)."""
    legs = answer.get("legs", [])
    line = {
        "campaign": campaign, "family": run.family.name, "seed": run.seed,
        "fingerprint": run.fingerprint, "scenario": run.scenario.as_posix(),
        "command": run.command, "stations": list(run.family.stations),
        "status": answer["status"], "error": answer.get("error"),
        "legs": legs, "wall_time_s": answer.get("wall_time_s"),
        "cpu_time_s": answer.get("cpu_time_s"),
        "recording": None, "recording_matches": answer.get("recording_matches"),
    }
    ok = answer["status"] == "done" and met(legs, run.task)
    line["met"] = ok
    line["miss"] = None if ok else (first_miss(legs, run.task) if answer["status"] == "done"
                                    else answer["status"])
    data = answer.get("recording")
    if data:
        rel = Path("recordings") / run.family.name / f"seed-{run.seed}.mcap"
        (out_dir / rel).parent.mkdir(parents=True, exist_ok=True)
        (out_dir / rel).write_bytes(data)
        line["recording"] = rel.as_posix()
    return line


def pending_runs(runs: list[Run], results: list[dict], results_path: Path) -> list[Run]:
    """The runs not yet in ``results`` (finished by an earlier invocation).

    Raises
    ------
    CampaignError
        When a run there was made from a different spec (another scenario or settings).
    """
    done = {(r.get("family"), r.get("seed")): r.get("fingerprint") for r in results}
    out = []
    for run in runs:
        fp = done.get(run.key)
        if fp is None:
            out.append(run)
        elif fp != run.fingerprint:
            raise CampaignError(
                f"{results_path}: run {run.family.name} seed {run.seed} was made from a "
                "different spec (another scenario or other legs); use a new --out folder")
    return out


def interleaved(runs: list[Run]) -> list[Run]:
    """``runs`` in the order they are submitted: the first seed of every family, then the
    second, ...; a campaign cut short has then run every family about equally often.

    >>> from types import SimpleNamespace as S
    >>> a, b = S(name="a", seeds=(1, 2)), S(name="b", seeds=(5, 6))
    >>> runs = [S(family=f, seed=s) for f in (a, b) for s in f.seeds]
    >>> [(r.family.name, r.seed) for r in interleaved(runs)]
    [('a', 1), ('b', 5), ('a', 2), ('b', 6)]
    """
    order: dict[str, int] = {}
    for r in runs:
        order.setdefault(r.family.name, len(order))
    return sorted(runs, key=lambda r: (r.family.seeds.index(r.seed), order[r.family.name]))


def run_campaign(campaign: str, runs: list[Run], out_dir: Path, *, workers: int,
                 scheduler: str | None = None,
                 on_start: Callable[[Progress], None] | None = None,
                 on_result: Callable[[dict, Progress], None] | None = None) -> list[dict]:
    """Run what ``results.jsonl`` in ``out_dir`` does not hold yet; return every result
    of ``runs`` (old and new), in the order of ``runs``.

    ``on_start`` is called once the cluster is up, ``on_result`` after each line is written.
    """
    results_path = out_dir / "results.jsonl"
    by_key = {(r.get("family"), r.get("seed")): r for r in read_results(results_path)}
    todo = interleaved(pending_runs(runs, list(by_key.values()), results_path))
    progress = Progress(total=len(runs), skipped=len(runs) - len(todo))
    try:
        _run_todo(campaign, todo, out_dir, results_path, by_key, progress, workers, scheduler,
                  on_start, on_result)
    except KeyboardInterrupt:
        raise Interrupted([by_key[r.key] for r in runs if r.key in by_key], progress) \
            from None
    return [by_key[r.key] for r in runs if r.key in by_key]


def _run_todo(campaign, todo, out_dir, results_path, by_key, progress, workers, scheduler,
              on_start, on_result) -> None:
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    if todo:
        with ResultsFile(results_path) as store, dask_client(workers, scheduler) as client:
            progress.workers = sum(client.nthreads().values())
            if on_start is not None:
                on_start(progress)
            stamp = f"{time.time_ns():x}"
            queue = list(reversed(todo))
            futures: dict = {}

            def submit() -> object:
                run = queue.pop()
                fut = client.submit(run_task, run.task, pure=False,
                                    key=f"robias-run-{stamp}-{run.family.name}-{run.seed}")
                futures[fut.key] = run
                return fut

            # at most one run per worker thread in flight: a worker that dies holds only the
            # run it was executing, and only that run becomes "crashed"
            window = max(progress.workers, 1)
            pending = as_completed([submit() for _ in range(min(window, len(queue)))],
                                   loop=client.loop)
            for fut in pending:
                run = futures.pop(fut.key)
                try:
                    answer = fut.result()
                except KilledWorker as exc:
                    answer = {"status": "crashed", "legs": [],
                              "error": f"the worker running it died ({exc})"}
                except Exception as exc:  # cancelled, or failed outside run_task
                    answer = {"status": "error", "legs": [],
                              "error": f"{type(exc).__name__}: {exc}"}
                line = result_line(campaign, run, answer, out_dir)
                store.append(line)
                fut.release()
                by_key[run.key] = line
                progress.done += 1
                progress.failed += not line["met"]
                if on_result is not None:
                    on_result(line, progress)
                window = max(sum(client.nthreads().values()), 1)
                while queue and len(futures) < window:
                    pending.add(submit())
    elif on_start is not None:
        on_start(progress)
