"""The status panel: navigator state, plan, pose and its error, last fix, doors, speed, time."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from rich.text import Text
from textual.geometry import Region
from textual.reactive import reactive
from textual.widget import Widget

from robias_console.tui.door_names import door_name
from robias_console.tui.driver import speed_label
from robias_console.tui.view import RobotView


@dataclass(frozen=True)
class ConsoleInfo:
    """What the console itself adds to the robot's view: mode, pace, recording."""

    mode: str = "live"                  # "live" | "replay"
    speed: float = 1.0
    paused: bool = False
    recording: str | None = None        # path of the recording being written
    replay_end: float | None = None     # length of the recording (s), in replay mode
    door_names: dict = field(default_factory=dict, compare=False)  # {(x, y): name} of the map


LABEL_W = 7


def _pose(p) -> str:
    if p is None:
        return "-"
    return f"{p.x:.2f} {p.y:.2f} {math.degrees(p.theta) % 360:.1f}°"


def _sequence(seq: tuple[int, ...], current: int | None, width: int) -> str:
    if not seq:
        return "-"
    words = [f"[{n}]" if n == current else str(n) for n in seq]
    if current in seq:  # keep the current waypoint in sight when the line is too long
        i = seq.index(current)
        while len(" ".join(words)) > width and i > 0:
            words.pop(0)
            i -= 1
            words[0] = "…" + words[0] if not words[0].startswith("…") else words[0]
    text = " ".join(words)
    return text if len(text) <= width else text[: width - 1] + "…"


def status_rows(view: RobotView, info: ConsoleInfo, width: int = 28) -> list[tuple[str, str, str]]:
    """The panel's rows as ``(label, value, style)``; pure, so that it can be tested as text.

    >>> rows = status_rows(RobotView(), ConsoleInfo())
    >>> rows[0]
    ('State', 'ready', 'bold')
    """
    value_w = max(width - LABEL_W, 8)
    rows: list[tuple[str, str, str]] = []
    state_style = "bold red" if view.state == "wait_resume" else "bold"
    rows.append(("State", view.state, state_style))
    rows.append(("Target", "-" if view.target is None else str(view.target), ""))
    rows.append(("Point", "-" if view.waypoint is None else str(view.waypoint), ""))
    rows.append(("Plan", _sequence(view.sequence, view.waypoint, value_w), ""))
    rows.append(("Pose", _pose(view.estimate), ""))
    if view.truth is not None:
        rows.append(("Truth", _pose(view.truth), "dim"))
        err = view.error
        assert err is not None
        style = "yellow" if err[0] > 0.3 else ""
        rows.append(("Error", f"{err[0]:.2f} m {math.degrees(err[1]):+.1f}°", style))
    fix = view.fix
    if fix is None:
        rows.append(("Fix", "none yet", "dim"))
    else:
        rows.append(("Fix", f"{fix.method} @{fix.point} {fix.correction_m:.2f} m", "green"))
    if view.doors:
        closed = sorted((x, y) for (x, y), is_open in view.doors.items() if not is_open)
        text = f"{len(view.doors) - len(closed)} open"
        if closed:
            text += ", shut: " + "; ".join(
                door_name(info.door_names, (x, y)) or f"{x:.2f},{y:.2f}" for x, y in closed)
        rows.append(("Doors", text, "yellow" if closed else ""))
    else:
        rows.append(("Doors", "-", "dim"))
    v, w = (0.0 if abs(c) < 0.005 else c for c in view.velocity)  # no "-0.00"
    rows.append(("Speed", f"{v:.2f} m/s {math.degrees(w):+.0f}°/s", ""))
    pace = "paused" if info.paused else "run"
    if info.mode == "replay":
        end = f"/{info.replay_end:.1f}" if info.replay_end is not None else ""
        rows.append(("Replay", f"{view.time:.1f}{end}s {speed_label(info.speed)} {pace}",
                     "bold"))
    else:
        rows.append(("Time", f"{view.time:.1f} s {speed_label(info.speed)} {pace}", ""))
    rows.append(("Rec", "off" if info.recording is None else f"on {info.recording}",
                 "" if info.recording is None else "bold red"))
    sensors = []
    if not view.laser_ok:
        sensors.append("laser missing")
    if not view.sonar_ok:
        sensors.append("sonar missing")
    if view.bumped:
        sensors.append("bumper")
    if sensors:
        rows.append(("Sensors", ", ".join(sensors), "bold red"))
    if view.outcome is not None:
        o = view.outcome
        rows.append(("Result", f"{o.result.value} {o.reason.value} ({o.station})",
                     "green" if o.ok else "red"))
    return rows


class StatusPanel(Widget):
    """Renders :func:`status_rows` of the reactive ``view`` and ``info``; a change refreshes
    only the rows that differ (the whole panel when their number changes)."""

    view: reactive[RobotView] = reactive(RobotView, repaint=False)
    info: reactive[ConsoleInfo] = reactive(ConsoleInfo, repaint=False)

    def __init__(self, *, id: str | None = None, classes: str | None = None):
        super().__init__(id=id, classes=classes)
        self._shown: list[tuple[str, str, str]] = []

    def watch_view(self) -> None:
        self._update()

    def watch_info(self) -> None:
        self._update()

    def on_resize(self) -> None:
        self._shown = []
        self._update()

    def _update(self) -> None:
        if not self.is_mounted:
            return
        new = self._lines(max(self.size.width, 20))
        old, self._shown = self._shown, new
        if len(new) != len(old):
            self.refresh(layout=True)
            return
        for y, (a, b) in enumerate(zip(old, new, strict=True)):
            if a != b:
                self.refresh(Region(0, y, self.size.width, 1))

    def _lines(self, width: int) -> list[tuple[str, str, str]]:
        """Rows wrapped to ``width``: a long value goes on under its label."""
        room = max(width - LABEL_W, 4)
        out = []
        for label, value, style in status_rows(self.view, self.info, width):
            chunks = _wrap(value, room)
            out.append((label, chunks[0], style))
            out.extend(("", c, style) for c in chunks[1:3])
        return out

    def render(self) -> Text:
        width = max(self.size.width, 20)
        out = Text(no_wrap=True, overflow="ellipsis")
        for i, (label, value, style) in enumerate(self._lines(width)):
            if i:
                out.append("\n")
            out.append(f"{label:<{LABEL_W}}", "dim")
            out.append(value, style)
        return out

    def get_content_height(self, container, viewport, width: int) -> int:
        return len(self._lines(max(width, 20)))


def _wrap(value: str, room: int) -> list[str]:
    """Split at spaces into pieces of at most ``room`` cells (a long word is cut).

    >>> _wrap("shut 16200,8350 12600,8350", 16)
    ['shut 16200,8350', '12600,8350']
    """
    lines, cur = [], ""
    for word in value.split(" "):
        cand = f"{cur} {word}" if cur else word
        if len(cand) <= room:
            cur = cand
            continue
        if cur:
            lines.append(cur)
        cur = word[:room]
    lines.append(cur)
    return lines
