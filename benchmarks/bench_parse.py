"""How fast the map files are parsed and checked, and plans made.

Goals: parse and fully validate both IAS files in at most 5 ms (issue 15; the console's
editor validates on every keystroke), each time from the texts (a new world, so nothing
cached for the old one helps); plan on a 10,000-point graph in under 50 ms; draw the IAS
walls on a 200 x 60 canvas well under 5 ms. Times are CPU times (``time.process_time``), so
that other work on the machine does not count.

Run: ``.venv/bin/python benchmarks/bench_parse.py``
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from core.interpoints import parse_interpoints
from core.planner import build_graph, plan
from core.world import parse_world
from robias_console.mapview import Canvas, Viewport

MAP = Path(__file__).resolve().parent.parent / "maps" / "ias"


def timeit(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Median and best CPU time of ``fn`` in milliseconds."""
    fn()  # warm up (imports, caches of other objects)
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append((time.process_time() - t0) * 1000.0)
    return statistics.median(times), min(times)


def synthetic_waypoints(n_side: int = 100, seed: int = 1) -> str:
    """A ``n_side`` x ``n_side`` grid of points 2 m apart, 4-connected, with random costs
    in 1.0..1.5 and some diagonals: an interpoints.txt text of n_side**2 points."""
    rng = np.random.default_rng(seed)
    lines = []
    num = lambda i, j: 1 if (i, j) == (0, 0) else 31 + i * n_side + j  # noqa: E731
    for i in range(n_side):
        for j in range(n_side):
            lines.append(f"{num(i, j)} {1000 + 2000 * j} {1000 + 2000 * i}")
    for i in range(n_side):
        for j in range(n_side):
            if j + 1 < n_side:
                lines.append(f"EDGE {num(i, j)} {num(i, j + 1)} {rng.uniform(1.0, 1.5):.2f}")
            if i + 1 < n_side:
                lines.append(f"EDGE {num(i, j)} {num(i + 1, j)} {rng.uniform(1.0, 1.5):.2f}")
    return "\n".join(lines)


def main() -> None:
    wtext = (MAP / "Ias.wld").read_text()
    ptext = (MAP / "interpoints.txt").read_text()

    def parse_both():
        w = parse_world(wtext)
        return parse_interpoints(ptext, w)

    wp = parse_both()
    assert wp.ok, wp.diagnostics
    print("IAS files (153 segments, 25 points, 25 edges, 25 corners), CPU ms")
    med, best = timeit(lambda: parse_world(wtext), 50)
    print(f"  parse Ias.wld                               {med:7.2f} ms  (best {best:.2f})")
    world = parse_world(wtext)
    med, best = timeit(lambda: parse_interpoints(ptext), 50)
    print(f"  parse interpoints.txt, graph checks only    {med:7.2f} ms  (best {best:.2f})")
    med, best = timeit(lambda: parse_interpoints(ptext, world), 50)
    print(f"  parse + validate interpoints, same world    {med:7.2f} ms  (best {best:.2f})")
    med, best = timeit(parse_both, 100)
    print(f"  parse + fully validate both files (goal 5)  {med:7.2f} ms  (best {best:.2f})")

    print("Map rasteriser, IAS walls")
    vp = Viewport.fit(world.bounds, 200, 60)
    for braille in (False, True):
        def draw(braille=braille):
            c = Canvas(200, 60, braille=braille)
            c.segments(world.segments, vp)
            return c.render()
        med, best = timeit(draw, 200)
        mode = "Braille" if braille else "lines  "
        print(f"  200 x 60 {mode}, draw + render (goal 5) {med:7.2f} ms  (best {best:.2f})")

    print("Planner, synthetic 100 x 100 grid (10,000 points, 19,800 edges)")
    stext = synthetic_waypoints()
    t0 = time.process_time()
    swp = parse_interpoints(stext)
    t_parse = (time.process_time() - t0) * 1000.0
    print(f"  parse + graph checks                        {t_parse:7.0f} ms  (once)")
    t0 = time.process_time()
    g = build_graph(swp)
    t_build = (time.process_time() - t0) * 1000.0
    print(f"  build_graph                                 {t_build:7.0f} ms  (once)")
    far = 31 + 99 * 100 + 99
    mid = 31 + 50 * 100 + 50
    med, best = timeit(lambda: plan(g, 1, far), 10)
    print(f"  plan corner to corner (goal 50)             {med:7.2f} ms  (best {best:.2f})")
    med, best = timeit(lambda: plan(g, 1, mid), 10)
    print(f"  plan corner to centre                       {med:7.2f} ms  (best {best:.2f})")


if __name__ == "__main__":
    main()
