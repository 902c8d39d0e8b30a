"""Draw the mission draw's reachability rule at work (docs/sweeps.md, "Missions no law can
fly"): the same start, facing the closed end of a dead end, in a street 16 m wide (too narrow
to turn in: refused) and 28 m wide (a U-turn fits: kept), with every state the search reached.

    python tools/reach_figure.py [--out docs/figures/reach_dead_end.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from shapely.geometry import box

from sim3d.atomic import write_atomically
from sim3d.cities.model import Building
from sim3d.cities.reachability import FreeSpace, ReachRule, mission_reach

START_NE_M, GOAL_NE_M = (50.0, 100.0), (5.0, 30.0)  # facing north, 70 m from the end wall
ACCEPTANCE_M = 20.0


def dead_end_city(width_m: float) -> SimpleNamespace:
    """A street `width_m` wide running north to a wall, between two 40 m blocks; the map
    (200 m square, walled) is open to the south."""
    west = box(60.0, 20.0, 100.0 - width_m / 2, 140.0).union(box(60.0, 120.0, 140.0, 140.0))
    east = box(100.0 + width_m / 2, 20.0, 140.0, 140.0)
    buildings = (Building(west, 40.0), Building(east, 40.0))
    return SimpleNamespace(
        buildings=buildings, clutter=(), extent_m=(200.0, 200.0), wall_height_m=50.0
    )


def draw(ax, width_m: float, rule: ReachRule) -> None:
    city = dead_end_city(width_m)
    space = FreeSpace(city, 30.0, rule)
    visited: list[tuple[float, float]] = []
    verdict = mission_reach(space, START_NE_M, 0.0, GOAL_NE_M, ACCEPTANCE_M, rule, visited)
    for b in city.buildings:
        xs, ys = b.footprint.exterior.xy
        ax.fill(xs, ys, color="0.45")
    if visited:
        north, east = zip(*visited, strict=True)
        ax.scatter(east, north, s=1.5, color="tab:orange", label="states the search reached")
    ax.add_patch(plt.Circle(GOAL_NE_M[::-1], ACCEPTANCE_M, fill=False, ls="--", color="tab:blue"))
    ax.plot(*GOAL_NE_M[::-1], "+", color="tab:blue", ms=12, mew=2, label="goal, acceptance")
    ax.plot(*START_NE_M[::-1], "o", color="tab:green", ms=8, label="start")
    ax.annotate(
        "",
        xy=(START_NE_M[1], START_NE_M[0] + 14),
        xytext=START_NE_M[::-1],
        arrowprops={"arrowstyle": "->", "color": "tab:green", "lw": 2},
    )
    ax.set_title(f"street {width_m:g} m wide: {verdict.value}")
    ax.set_xlim(0, 200), ax.set_ylim(0, 160), ax.set_aspect("equal")
    ax.set_xlabel("east (m)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("docs/figures/reach_dead_end.png"))
    args = p.parse_args()
    rule = ReachRule()
    fig, axes = plt.subplots(1, 2, figsize=(11, 5), sharey=True)
    for ax, width_m in zip(axes, (16.0, 28.0), strict=True):
        draw(ax, width_m, rule)
    axes[0].set_ylabel("north (m)")
    axes[1].legend(loc="upper right", fontsize=8)
    fig.suptitle(
        f"A start facing a dead end: the aircraft turns no tighter than "
        f"{rule.turn_radius_m:g} m and keeps {rule.clearance_m:g} m from the walls",
        fontsize=11,
    )
    fig.tight_layout()
    write_atomically(args.out, lambda f: fig.savefig(f, format="png", dpi=90))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
