"""Did the other way have room? For each failure of a sweep that ends in a committed turn, the
turn each way from the moment that commitment began, against the city's real footprints
(docs/where_users_fly.md, "What is left").

    python tools/commit_room_truth.py docs/data/where_users_fly/hit45_s2_calm [RUN ...]

Each failure is flown again (the same flight, bit for bit, as tools/failure_gallery.py does).
From the aircraft's position and heading when its last commitment began, a coordinated turn at
the law's bank limit (radius V^2 / (g tan bank)) is followed each way until it comes within
CLEARANCE_M of a building taller than the flight altitude less 1 m: the free arc, in degrees,
360 for a whole circle. Ground truth the law does not have (its beams see two points ahead);
the roll-in and any wind drift are left out, so the arcs are an upper bound. Printed: one line
a failure, then how many chose a blocked way while the other way had a whole circle.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from failure_gallery import fly_command
from shapely.geometry import Point, Polygon
from shapely.strtree import STRtree

from sim3d.cities.generate import generate_city
from sim3d.cities.registry import load_preset
from sim3d.cli.fly import scenario_from_args
from sim3d.cli.main import build_parser
from sim3d.config.flight import resolve_flight
from sim3d.loop import fly
from sim3d.output.recorder import MemoryRecorder
from sim3d.studies.sweep_table import read_results

CLEARANCE_M = 1.5  # the arc is blocked this near a footprint (the airframe's radius is 0.71 m)
GRAVITY_MPS2 = 9.81


def turn_radius_m(speed_mps: float, bank_deg: float) -> float:
    """A coordinated level turn's radius (m)."""
    return speed_mps**2 / (GRAVITY_MPS2 * math.tan(math.radians(bank_deg)))


def flown_again(row, sweep: dict):
    """The scenario that flies sweep row `row` again, bit for bit (`sweep`: its sweep.json)."""
    city_mission = sweep.get("draw", {}).get("source") == "city"
    argv = fly_command(row, row.setting, sweep["fixed"], Path("unused.png"), None, city_mission)
    return scenario_from_args(build_parser().parse_args(argv[: argv.index("--plot")]))


def free_arc_deg(
    north_m: float, east_m: float, heading_rad: float, radius_m: float, right: bool, tree, polys
) -> int:
    """Degrees of a turn (right or left) from this pose before it passes within CLEARANCE_M of
    one of `polys` (ENU east/north footprints, `tree` their STRtree); 360 if none."""
    s = 1.0 if right else -1.0
    # The turn's centre, beside the aircraft on the turn's side (north, east).
    c_n = north_m - s * radius_m * math.sin(heading_rad)
    c_e = east_m + s * radius_m * math.cos(heading_rad)
    start = math.atan2(north_m - c_n, east_m - c_e)  # about the centre, from east, anticlockwise
    for deg in range(1, 361):
        a = start - s * math.radians(deg)  # a right turn is clockwise seen from above
        p = Point(c_e + radius_m * math.cos(a), c_n + radius_m * math.sin(a))
        if any(polys[i].distance(p) < CLEARANCE_M for i in tree.query(p.buffer(CLEARANCE_M))):
            return deg
    return 360


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep", type=Path, help="a sweep folder (results.csv, sweep.json)")
    p.add_argument("runs", nargs="*", type=int, help="only these runs (default: every failure)")
    args = p.parse_args()
    sweep = json.loads((args.sweep / "sweep.json").read_text())
    counts = {"commitments": 0, "other way whole": 0, "both blocked": 0}
    for row in read_results(args.sweep / "results.csv"):
        if row.reached or (args.runs and row.run not in args.runs):
            continue
        scenario = flown_again(row, sweep)
        recorder = MemoryRecorder()
        flight = fly(scenario, recorder=recorder)
        modes = [o.mode.name for o in recorder.outputs]
        if not modes[-1].startswith("COMMIT"):
            print(f"run {row.run}: ends in {modes[-1].lower()}")
            continue
        i = len(modes) - 1
        while i > 0 and modes[i - 1] == modes[-1]:
            i -= 1
        state, out = recorder.states[i], recorder.outputs[i]
        city = generate_city(load_preset(row.city), row.seed)
        polys: list[Polygon] = [
            b.footprint for b in city.buildings if b.height_m > state.altitude_m - 1.0
        ]
        tree = STRtree(polys)
        resolved = resolve_flight(scenario, city)
        radius_m = turn_radius_m(resolved.mission.airspeed_mps, resolved.controller.bank_limit_deg)
        north_m, east_m = float(state.pos_ned_m[0]), float(state.pos_ned_m[1])
        arcs = {
            right: free_arc_deg(north_m, east_m, state.yaw_rad, radius_m, right, tree, polys)
            for right in (False, True)
        }
        chose_right = modes[-1] == "COMMIT_RIGHT"
        chosen, other = arcs[chose_right], arcs[not chose_right]
        counts["commitments"] += 1
        counts["other way whole"] += chosen < 360 and other == 360
        counts["both blocked"] += chosen < 360 and other < 360
        print(
            f"run {row.run}: {modes[-1].lower()} from {state.time_s:.1f} s to "
            f"{flight.result.metrics.time_s:.1f} s; D_L {out.left.obstacle_m:.1f} m, "
            f"D_R {out.right.obstacle_m:.1f} m; free arc left {arcs[False]} deg, "
            f"right {arcs[True]} deg",
            flush=True,
        )
    print(
        f"{counts['commitments']} failures end in a commitment: in {counts['other way whole']} "
        f"the other way had a whole circle, in {counts['both blocked']} both ways were blocked"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
