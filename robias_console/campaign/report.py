"""The end of a campaign on the terminal: a table per family and the failures to act on."""

from __future__ import annotations

from rich import box
from rich.console import Group
from rich.table import Table
from rich.text import Text


def _m(v: float | None) -> str:
    return "-" if v is None else f"{v:.3f}"


def family_table(summary: dict) -> Table:
    """Runs, legs OK, success rate, contacts (of them driving forward), mean/worst final
    error of every family."""
    t = Table(title=f"Campaign {summary['campaign']}", box=box.SIMPLE_HEAD, pad_edge=False,
              caption="legs OK of legs planned; final error (m) of OK legs; "
                      "met: runs that ended as the family expects; "
                      "contacts: all (driving forward)")
    for col in ("family", "runs", "met", "legs OK", "success", "contacts", "mean err",
                "worst err", "worst hdg", "crashed"):
        t.add_column(col, justify="left" if col == "family" else "right", no_wrap=True)
    rows = summary["families"] + ([summary["total"]] if len(summary["families"]) > 1 else [])
    for i, f in enumerate(rows):
        t.add_row(f["family"], str(f["runs"]), str(f["runs_met"]),
                  f"{f['legs_ok']}/{f['legs_planned']}", f"{100 * f['success_rate']:.1f} %",
                  f"{f['contacts']} ({f.get('forward_contacts', 0)})",
                  _m(f["mean_final_error_m"]), _m(f["worst_final_error_m"]),
                  "-" if f["worst_heading_error_deg"] is None
                  else f"{f['worst_heading_error_deg']:.1f}°",
                  str(f["crashed"]), end_section=i == len(summary["families"]) - 1)
    return t


def failures_text(summary: dict, out_shown: str = ".", limit: int = 30) -> Text:
    """The failed runs, each with the command that reproduces it (at most ``limit``);
    recordings are shown under the output folder ``out_shown``."""
    fails = summary["failures"]
    out = Text()
    if not fails:
        out.append("Every run ended as its family expects.\n", style="green")
        return out
    out.append(f"{len(fails)} run(s) did not end as expected:\n", style="bold red")
    for f in fails[:limit]:
        what = f["miss"] if f["status"] == "done" else f"{f['status']}: {f['error']}"
        out.append(f"  {f['family']} seed {f['seed']}: {what}\n")
        out.append(f"    {f['command']}\n", style="cyan")
        if f.get("recording"):
            out.append(f"    robias replay {out_shown}/{f['recording']} --check\n",
                       style="cyan")
    if len(fails) > limit:
        out.append(f"  ... and {len(fails) - limit} more in summary.json\n")
    return out


def report(summary: dict, out_shown: str) -> Group:
    """Everything printed at the end of ``robias campaign``."""
    inv = summary["invocation"]
    head = Text()
    if inv["new_runs"]:
        head.append(f"{inv['new_runs']} run(s) on {inv['workers']} worker(s) in "
                    f"{inv['wall_time_s']:.1f} s: {inv['runs_per_minute']:.1f} runs per minute\n")
    skipped = summary["runs"] - inv["new_runs"]
    if skipped > 0:
        head.append(f"{skipped} run(s) were already in {out_shown}/results.jsonl\n")
    fails = failures_text(summary, out_shown)
    tail = Text(f"results: {out_shown}/results.jsonl, summary: {out_shown}/summary.json\n",
                style="dim")
    return Group(head, family_table(summary), fails, tail)
