"""What ``robias info`` says about a recording: duration, channels, map, scenario, outcomes."""

from __future__ import annotations

import hashlib

from core.frames import CYCLE_S
from robias_console.recording import channels as ch
from robias_console.recording import codec
from robias_console.recording.foxglove import short
from robias_console.recording.reader import Recording


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]


def _lines(text: str) -> int:
    return len(text.splitlines())


def summarize(rec: Recording) -> dict:
    """A JSON-ready summary of ``rec``.

    Keys: file, bytes, complete, problem, damage (found after an intact data section: the
    recording was read from its data section), format_version, software_version, library,
    duration_s, cycles, first_cycle, last_cycle, bytes_per_minute, map, scenario, seed,
    commands (as recorded: cycle, kind, args and a ``source`` when not the operator),
    outcomes, channels (topic -> {schema, messages}).
    """
    cycles = rec.inputs  # frames and commands: the outputs are not needed here
    minutes = rec.duration_s / 60.0 if cycles else 0.0
    return {
        "file": str(rec.path),
        "bytes": rec.file_size,
        "complete": rec.complete,
        "problem": rec.problem,
        "damage": rec.damage,
        "format_version": rec.format_version,
        "software_version": rec.software_version,
        "library": rec.library,
        "duration_s": round(rec.duration_s, 3),
        "cycles": len(cycles),
        "first_cycle": cycles[0].cycle if cycles else None,
        "last_cycle": cycles[-1].cycle if cycles else None,
        "bytes_per_minute": round(rec.file_size / minutes) if minutes > 0 else None,
        "map": {
            "dir": rec.map_dir,
            "world": {"name": ch.ATTACH_WORLD, "lines": _lines(rec.world_text),
                      "sha256": _sha(rec.world_text)},
            "interpoints": {"name": ch.ATTACH_INTERPOINTS, "lines": _lines(rec.interpoints_text),
                            "sha256": _sha(rec.interpoints_text)},
        },
        "scenario": {"name": rec.scenario_name, "lines": _lines(rec.scenario_text),
                     "sha256": _sha(rec.scenario_text) if rec.scenario_text else None},
        "seed": rec.seed,
        "commands": [codec.encode_command(cy.cycle, c) for cy in cycles for c in cy.commands],
        "outcomes": [{"result": o.result.value, "reason": o.reason.value, "station": o.station,
                      "message": o.message} for o in rec.outcomes],
        "channels": {topic: {"schema": rec.schema_names.get(topic, ""), "messages": n}
                     for topic, n in sorted(rec.channel_counts.items())},
    }


def _size(n: int) -> str:
    for unit, k in (("MB", 1e6), ("kB", 1e3)):
        if n >= k:
            return f"{n / k:.1f} {unit}"
    return f"{n} B"


def format_summary(s: dict) -> str:
    """The summary as the text ``robias info`` prints."""
    status = "complete" if s["complete"] else f"INCOMPLETE ({s['problem']})"
    if s.get("damage"):
        status += f", DAMAGED after its data section ({s['damage']}; read from the data section)"
    lines = [
        f"recording   {s['file']}  {_size(s['bytes'])}, {status}",
        f"written by  robias {s['software_version']} (format {s['format_version']}, "
        f"{s['library']})",
    ]
    if s["cycles"]:
        lines.append(f"duration    {s['duration_s']:.1f} s simulated, {s['cycles']} cycles "
                     f"({s['first_cycle']}..{s['last_cycle']})"
                     + (f", {_size(s['bytes_per_minute'])}/min" if s["bytes_per_minute"]
                        else ""))
    else:
        lines.append("duration    no complete cycle recorded")
    m = s["map"]
    lines.append(f"map         {m['dir'] or '?'}  ({m['world']['name']} {m['world']['lines']} "
                 f"lines, {m['interpoints']['name']} {m['interpoints']['lines']} lines)")
    sc = s["scenario"]
    lines.append(f"scenario    {sc['name'] or '(none)'}"
                 + (f" ({sc['lines']} lines)" if sc["sha256"] else " (map only)")
                 + f", seed {s['seed']}")
    if s["commands"]:
        cmds = ", ".join(f"{c['kind']} {_args(c['args'])} @{c['cycle'] * CYCLE_S:.1f}s"
                         for c in s["commands"][:8])
        more = f" (+{len(s['commands']) - 8} more)" if len(s["commands"]) > 8 else ""
        lines.append(f"commands    {cmds}{more}")
    if s["outcomes"]:
        for i, o in enumerate(s["outcomes"]):
            lines.append(f"{'outcomes' if i == 0 else '':12s}{o['result']} {o['reason']} "
                         f"(station {o['station']}): \"{o['message']}\"")
    else:
        lines.append("outcomes    none")
    lines.append("channels")
    width = max((len(t) for t in s["channels"]), default=10)
    for topic, c in s["channels"].items():
        lines.append(f"  {topic:{width}s}  {c['schema']:26s} {c['messages']:7d}")
    return "\n".join(lines)


def _args(args: dict) -> str:
    """A command's argument values in a few words (a loaded waypoint file by its size)."""
    return " ".join(short(v) for v in args.values())
