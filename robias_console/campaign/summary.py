"""The figures of a campaign, per family, from its results (pure functions).

A family's *legs planned* are its runs times the stations each run drives to; *legs OK* the
legs that ended OK; the *success rate* their ratio (a leg not driven, because the tour
stopped or the run crashed, counts as not OK). Final errors are those of OK legs.

Examples
--------
>>> leg = {"outcome": "OK", "reason": "reached", "final_error_m": 0.03,
...        "final_heading_error_deg": 1.0, "bumper_contacts": 0}
>>> line = {"family": "n", "seed": 1, "status": "done", "met": True, "legs": [leg],
...         "stations": [2]}
>>> s = summarise("c", ["n"], [line])
>>> s["families"][0]["success_rate"], s["families"][0]["worst_final_error_m"]
(1.0, 0.03)
"""

from __future__ import annotations

from collections import Counter


def _family(name: str, lines: list[dict]) -> dict:
    legs = [leg for r in lines for leg in r.get("legs", [])]
    ok = [leg for leg in legs if leg.get("outcome") == "OK"]
    errs = [leg["final_error_m"] for leg in ok if leg.get("final_error_m") is not None]
    herrs = [leg["final_heading_error_deg"] for leg in ok
             if leg.get("final_heading_error_deg") is not None]
    planned = sum(len(r.get("stations", [])) for r in lines)
    ends = Counter(f"{leg.get('outcome')} ({leg.get('reason')})" for leg in legs
                   if leg.get("outcome") != "OK")
    return {
        "family": name,
        "runs": len(lines),
        "runs_met": sum(bool(r.get("met")) for r in lines),
        "crashed": sum(r.get("status") == "crashed" for r in lines),
        "errors": sum(r.get("status") == "error" for r in lines),
        "legs_planned": planned,
        "legs_run": len(legs),
        "legs_ok": len(ok),
        "success_rate": len(ok) / planned if planned else 0.0,
        "contacts": sum(leg.get("bumper_contacts") or 0 for leg in legs),
        "forward_contacts": sum(leg.get("forward_contacts") or 0 for leg in legs),
        "mean_final_error_m": sum(errs) / len(errs) if errs else None,
        "worst_final_error_m": max(errs) if errs else None,
        "mean_heading_error_deg": sum(herrs) / len(herrs) if herrs else None,
        "worst_heading_error_deg": max(herrs) if herrs else None,
        "failed_legs": dict(sorted(ends.items())),
    }


def summarise(campaign: str, families: list[str], results: list[dict],
              wall_time_s: float | None = None, new_runs: int = 0, workers: int = 0) -> dict:
    """``summary.json``: the campaign's figures per family and its failures.

    ``wall_time_s``, ``new_runs`` and ``workers`` describe this invocation (runs per minute
    are of the runs it made, not of those skipped as already done).
    """
    by_family = {f: [r for r in results if r.get("family") == f] for f in families}
    fams = [_family(f, by_family[f]) for f in families]
    failures = [{"family": r["family"], "seed": r["seed"], "status": r.get("status"),
                 "miss": r.get("miss"), "error": r.get("error"), "command": r.get("command"),
                 "recording": r.get("recording")}
                for f in families for r in sorted(by_family[f], key=lambda r: r["seed"])
                if not r.get("met")]
    total = _family("all", results)
    out = {"campaign": campaign, "runs": len(results),
           "runs_met": sum(bool(r.get("met")) for r in results),
           "families": fams, "total": total, "failures": failures,
           "invocation": {"new_runs": new_runs, "workers": workers,
                          "wall_time_s": None if wall_time_s is None else round(wall_time_s, 3),
                          "runs_per_minute": None if not wall_time_s or not new_runs
                          else round(60.0 * new_runs / wall_time_s, 2)}}
    return out
