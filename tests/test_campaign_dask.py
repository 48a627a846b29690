"""``robias campaign`` on Dask: a local cluster, real ``dask scheduler``/``dask worker``
processes giving identical results, resuming after a kill, a dead worker's run "crashed"."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robias_console.campaign.store import read_results
from robias_console.cli import app

runner = CliRunner()
BIN = Path(sys.executable).parent
ROBIAS = str(BIN / "robias")
DASK = str(BIN / "dask")

# Short legs: GoTo(6) from station 5 (1.9 m) and GoTo(7) from station 8 (3.3 m).
SPEC = '''name = "tiny"
seeds = [1, 2]
goto = 6
[[family]]
name = "near"
scenario = "from5.toml"
[[family]]
name = "odo"
scenario = "from8.toml"
goto = 7
[family.odometry]
scale_error = [-0.02, 0.02]
[[family]]
name = "shut"
scenario = "pclabor_door_closed"
goto = 2
seeds = [1]
'''


def tiny_spec(folder: Path, seeds: str = "[1, 2]") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "from5.toml").write_text('name = "from 5"\nstart = 5\n')
    (folder / "from8.toml").write_text('name = "from 8"\nstart = 8\n')
    spec = folder / "tiny.toml"
    spec.write_text(SPEC.replace("[1, 2]", seeds))
    return spec


def same_part(lines: list[dict]) -> dict:
    """What must not depend on workers or scheduler: everything but wall times and paths."""
    out = {}
    for r in lines:
        legs = [{k: v for k, v in leg.items() if k != "wall_time_s"} for leg in r["legs"]]
        out[(r["family"], r["seed"])] = (r["status"], r["met"], r["fingerprint"], legs)
    return out


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """The tiny campaign on a local cluster of 2 worker processes."""
    d = tmp_path_factory.mktemp("local")
    spec = tiny_spec(d)
    result = runner.invoke(app, ["campaign", str(spec), "--workers", "2", "--out",
                                 str(d / "out"), "--record-failures"])
    return d / "out", result


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A real ``dask scheduler`` and one ``dask worker`` (1 thread, under its nanny) on
    127.0.0.1, set as the runner docs advise (no retry of a run whose worker died)."""
    d = tmp_path_factory.mktemp("cluster")
    env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="0",
               DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0")
    sfile = d / "scheduler.json"
    log = open(d / "dask.log", "w")  # noqa: SIM115 - closed at teardown
    sched = subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0",
                              "--no-dashboard", "--scheduler-file", str(sfile)],
                             env=env, stdout=log, stderr=log)
    procs = [sched]
    try:
        for _ in range(300):
            if sfile.exists() and sfile.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sfile.read_text())["address"]
        procs.append(subprocess.Popen(
            [DASK, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
             "--host", "127.0.0.1"], env=env, stdout=log, stderr=log))
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(1, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
        log.close()


def test_a_local_cluster_campaign_writes_a_result_per_run_and_a_summary(local):
    out, result = local
    assert result.exit_code == 1, result.output  # the door of "shut" is closed
    lines = read_results(out / "results.jsonl")
    assert sorted((r["family"], r["seed"]) for r in lines) == [
        ("near", 1), ("near", 2), ("odo", 1), ("odo", 2), ("shut", 1)]
    assert all(r["status"] == "done" for r in lines)
    assert [r["met"] for r in lines if r["family"] == "shut"] == [False]
    summary = json.loads((out / "summary.json").read_text())
    assert [f["family"] for f in summary["families"]] == ["near", "odo", "shut"]
    assert summary["families"][0]["legs_ok"] == 2 and summary["runs_met"] == 4
    assert summary["failures"][0]["miss"] == "GoTo(2) ERROR (door closed)"
    assert "near" in result.output and "success" in result.output
    assert "robias goto 2 --scenario" in result.output  # the failure's reproducer


def test_family_option_runs_and_reports_only_the_named_families(local, tmp_path):
    out, _ = local
    again = tmp_path / "out"
    again.mkdir()
    # only "near" is finished here: without --family, "odo" and "shut" would run
    (again / "results.jsonl").write_text("".join(
        json.dumps(r) + "\n" for r in read_results(out / "results.jsonl")
        if r["family"] == "near"))
    result = runner.invoke(app, ["campaign", str(out.parent / "tiny.toml"), "--family", "near",
                                 "--workers", "1", "--out", str(again), "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert [f["family"] for f in summary["families"]] == ["near"]
    assert summary["runs"] == 2 and summary["invocation"]["new_runs"] == 0
    assert sorted({r["family"] for r in read_results(again / "results.jsonl")}) == ["near"]
    assert sorted(p.name for p in (again / "scenarios").iterdir()) == ["near"]


def test_a_failed_run_is_recorded_again_and_the_recording_passes_the_replay_check(local):
    out, _ = local
    shut = next(r for r in read_results(out / "results.jsonl") if r["family"] == "shut")
    assert shut["recording"] == "recordings/shut/seed-1.mcap"
    assert shut["recording_matches"] is True
    assert all(r["recording"] is None for r in read_results(out / "results.jsonl")
               if r["met"])
    check = runner.invoke(app, ["replay", str(out / shut["recording"]), "--check"])
    assert check.exit_code == 0, check.output


def test_the_printed_command_reproduces_the_run(local):
    out, _ = local
    run = next(r for r in read_results(out / "results.jsonl") if r["family"] == "odo")
    args = run["command"].split()[1:]
    assert args[:2] == ["goto", "7"] and "--scenario" in args and "--seed" in args
    again = runner.invoke(app, [*args, "--json"])
    leg = json.loads(again.stdout)
    for key in ("final_error_m", "path_length_m", "sim_time_s", "outcome", "reason"):
        assert leg[key] == run["legs"][0][key]


def test_real_scheduler_and_worker_processes_give_identical_results(local, cluster, tmp_path):
    out, _ = local
    spec = tiny_spec(tmp_path)
    result = runner.invoke(app, ["campaign", str(spec), "--scheduler", cluster, "--out",
                                 str(tmp_path / "out")])
    assert result.exit_code == 1, result.output
    there = same_part(read_results(tmp_path / "out" / "results.jsonl"))
    assert there == same_part(read_results(out / "results.jsonl"))


def test_an_unreachable_scheduler_is_exit_2(tmp_path):
    spec = tiny_spec(tmp_path)
    result = runner.invoke(app, ["campaign", str(spec), "--scheduler", "tcp://127.0.0.1:9",
                                 "--out", str(tmp_path / "out")])
    assert result.exit_code == 2 and "cannot reach the Dask scheduler" in result.output


def _wait_lines(path: Path, n: int, proc: subprocess.Popen, timeout: float = 180.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        if len(read_results(path)) >= n:
            return
        time.sleep(0.05)
    raise AssertionError(f"{path}: fewer than {n} results (exit {proc.poll()})")


def test_a_killed_campaign_keeps_what_finished_and_resumes_without_repeating(tmp_path):
    spec = tiny_spec(tmp_path, "[1, 2, 3]")  # 6 runs: the kill comes after the first
    out = tmp_path / "out"
    results = out / "results.jsonl"
    proc = subprocess.Popen([ROBIAS, "campaign", str(spec), "--workers", "1", "--out",
                             str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_lines(results, 1, proc)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    before = read_results(results)
    assert 1 <= len(before) < 7
    with open(results, "ab") as f:  # as if the kill had come in the middle of a write
        f.write(b'{"family": "near", "seed": 3, "sta')
    result = runner.invoke(app, ["campaign", str(spec), "--workers", "1", "--out", str(out)])
    assert result.exit_code == 1, result.output  # "shut" fails, as it should
    assert f"{len(before)} run(s) were already in" in result.output
    after = read_results(results)
    keys = [(r["family"], r["seed"]) for r in after]
    assert len(keys) == 7 and len(set(keys)) == 7
    assert after[:len(before)] == before  # nothing finished was lost or redone
    assert results.read_bytes().count(b"\n") == 7  # the cut line is gone


def test_a_worker_that_dies_makes_its_run_crashed_and_the_campaign_goes_on(cluster, tmp_path):
    from distributed import Client

    spec = tiny_spec(tmp_path, "[1, 2]")
    out = tmp_path / "out"
    proc = subprocess.Popen([ROBIAS, "campaign", str(spec), "--scheduler", cluster, "--out",
                             str(out), "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL)
    with Client(cluster, timeout="30s") as client:
        end = time.monotonic() + 120
        while time.monotonic() < end and not any(
                k.startswith("robias-") for keys in client.processing().values() for k in keys):
            time.sleep(0.02)
        pids = client.run(os.getpid)
        for pid in pids.values():  # the worker process under its nanny (which restarts it)
            os.kill(pid, signal.SIGKILL)
    stdout, _ = proc.communicate(timeout=300)
    assert proc.returncode == 1
    lines = read_results(out / "results.jsonl")
    crashed = [r for r in lines if r["status"] == "crashed"]
    assert len(lines) == 5 and len(crashed) == 1
    assert crashed[0]["met"] is False and "--scenario" in crashed[0]["command"]
    assert all(r["status"] == "done" for r in lines if r is not crashed[0])
    summary = json.loads(stdout)
    assert sum(f["crashed"] for f in summary["families"]) == 1
    assert crashed[0]["command"] in [f["command"] for f in summary["failures"]]
