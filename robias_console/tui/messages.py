"""The log lines one cycle record brings: operator commands, navigator events, the outcome.

Pure: a record in, ``(text, kind)`` pairs out; the live and the replay screen write them into
their own message log. ``kind`` picks the style (and, in the log, whether a line is routine).
"""

from __future__ import annotations


def record_messages(rec) -> list[tuple[str, str]]:
    """The messages of one cycle record, in the order they happened.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> rec = NS(commands=(), output=NS(events=(NS(kind="localized", text="fix"),),
    ...          outcome=None))
    >>> record_messages(rec)
    [('fix', 'fix')]
    """
    out: list[tuple[str, str]] = []
    if rec.commands:
        from robias_console.recording.foxglove import args_text

        for c in rec.commands:
            out.append((f"operator: {c.kind} {args_text(c.args)}", "console"))
    for e in rec.output.events:
        kind = "fix" if e.kind.startswith("fix") or e.kind == "localized" else "event"
        out.append((e.text, kind))
    o = rec.output.outcome
    if o is not None:
        out.append((f'"{o.message}" ({o.result.value}, {o.reason.value}, station {o.station})',
                    "visitor" if o.ok else "error"))
    return out
