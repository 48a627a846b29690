"""``robias campaign SPEC.toml``: seeded runs over families of randomized scenarios, on Dask."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from robias_console.commands._run import fail


def register(app: typer.Typer) -> None:
    @app.command("campaign")
    def campaign_cmd(
        spec: Path = typer.Argument(..., help="Campaign spec (TOML), e.g. "
                                    "maps/ias/campaigns/nightly.toml.", dir_okay=False),
        workers: int = typer.Option(os.cpu_count() or 1, "--workers", min=1,
                                    show_default="the number of cores",
                                    help="Worker processes of the local Dask cluster."),
        scheduler: str = typer.Option(None, "--scheduler", help="Run on an existing Dask "
                                      "cluster instead, e.g. tcp://10.0.0.5:8786."),
        out: Path = typer.Option(None, "--out", file_okay=False,
                                 help="Output folder: results.jsonl, summary.json, scenarios/, "
                                 "recordings/ \\[default: campaign-<spec name>]. Runs already "
                                 "in its results.jsonl are skipped."),
        seeds: str = typer.Option(None, "--seeds", help="Seeds A..B (inclusive) for every "
                                  "family, instead of the spec's."),
        family: list[str] = typer.Option(None, "--family", metavar="NAME",
                                         help="Run only this family of the spec (repeat "
                                         "for several) \\[default: every family]."),
        record_failures: bool = typer.Option(False, "--record-failures",
                                             help="Re-run every failed run with recording on "
                                             "(OUT/recordings/, for `robias replay --check`)."),
        as_json: bool = typer.Option(False, "--json", help="Print summary.json instead of the "
                                     "tables."),
        map_dir: Path = typer.Option(None, "--map", file_okay=False,
                                     help="Map folder \\[default: the embedded IAS floor]."),
    ) -> None:
        """Run every family of SPEC (or those of --family) over its seeds, on Dask, and report.

        Each run is a plain scenario file under OUT/scenarios/ and the GoTo or tour of
        `robias goto/tour`, reproducible with the command the report prints. Exit 0 when
        every run ended as its family expects, 1 otherwise, 2 for a bad spec or usage.
        """
        from robias_console.campaign.plan import plan_runs
        from robias_console.campaign.randomize import RandomizeError
        from robias_console.campaign.report import report
        from robias_console.campaign.runner import CampaignError, Interrupted, run_campaign
        from robias_console.campaign.spec import SpecError, load_spec, parse_seeds
        from robias_console.campaign.store import write_json_atomic
        from robias_console.campaign.summary import summarise
        from robias_console.paths import default_map_dir
        from robias_console.session import SessionError, load_map

        md = map_dir if map_dir is not None else default_map_dir()
        try:
            files = load_map(md)
        except SessionError as exc:
            fail(str(exc))
        try:
            campaign = load_spec(spec, files, md)
            if family:
                campaign = campaign.with_families(family)
            if seeds is not None:
                campaign = campaign.with_seeds(parse_seeds(seeds, "--seeds", "command line"))
        except SpecError as exc:
            fail(str(exc))
        out_dir = out if out is not None else Path(f"campaign-{spec.stem}")
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
            runs = plan_runs(campaign, files, out_dir, str(out_dir),
                             str(map_dir) if map_dir is not None else None, record_failures)
        except RandomizeError as exc:
            fail(f"{spec}: {exc}")
        except OSError as exc:
            fail(f"{out_dir}: cannot write the campaign's files: {exc.strerror or exc}")

        err = Console(stderr=True)
        bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                       MofNCompleteColumn(), TextColumn("runs, {task.fields[failed]} failed"),
                       TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                       console=err, transient=True, disable=not err.is_terminal)
        task = bar.add_task(campaign.name, total=None, failed=0)
        t0 = time.perf_counter()

        state: dict = {}

        def started(p) -> None:
            nonlocal t0
            t0 = time.perf_counter()
            state["progress"] = p
            bar.update(task, total=p.total - p.skipped, description=campaign.name)
            where = scheduler or f"a local cluster of {p.workers} worker(s)"
            err.print(f"campaign {campaign.name}: {p.total} runs, {p.skipped} already done, "
                      f"{p.total - p.skipped} to run on {where}", highlight=False)

        def finished(line: dict, p) -> None:
            bar.update(task, advance=1, failed=p.failed)
            if not err.is_terminal:  # a log, e.g. under nohup: one line per run
                legs = line["legs"]
                ok = sum(leg["outcome"] == "OK" for leg in legs)
                what = "as expected" if line["met"] else f"FAILED: {line['miss']}"
                err.print(f"[{p.done}/{p.total - p.skipped}] {line['family']} seed "
                          f"{line['seed']}: {ok}/{len(line['stations'])} legs OK, {what} "
                          f"({line['wall_time_s'] or 0:.1f} s)", highlight=False)

        def terminated(signum, frame) -> None:
            raise KeyboardInterrupt  # SIGTERM ends the campaign as Ctrl-C does

        previous = signal.signal(signal.SIGTERM, terminated)
        interrupted = False
        try:
            with bar:
                results = run_campaign(campaign.name, runs, out_dir, workers=workers,
                                       scheduler=scheduler, on_start=started,
                                       on_result=finished)
        except CampaignError as exc:
            fail(str(exc))
        except Interrupted as exc:
            results, interrupted = exc.results, True
            state.setdefault("progress", exc.progress)
        finally:
            signal.signal(signal.SIGTERM, previous)
        wall = time.perf_counter() - t0
        p = state.get("progress")
        summary = summarise(campaign.name, [f.name for f in campaign.families], results,
                            wall_time_s=wall, new_runs=p.done if p else 0,
                            workers=p.workers if p else 0)
        summary["complete"] = len(results) == len(runs)
        write_json_atomic(out_dir / "summary.json", summary)
        if as_json:
            typer.echo(json.dumps(summary, indent=2))
        else:
            con = Console()
            if not con.is_terminal:
                con = Console(width=120)
            con.print(report(summary, str(out_dir)))
        if interrupted:
            err.print(f"interrupted after {len(results)} of {len(runs)} runs (the table is of "
                      f"those); the finished runs are in {out_dir}/results.jsonl: run the "
                      "same command again to go on", highlight=False)
            raise typer.Exit(130)
        raise typer.Exit(0 if summary["runs_met"] == len(runs) else 1)
