"""Which commitments decided the flight? Each commitment of a sweep's flights flown again with
its side reversed, one at a time (docs/where_users_fly.md, "A side chosen by the room of its turn").

    python tools/commit_flip.py docs/data/where_users_fly/hit45_s2_calm --successes 40

The sweep's failures (and its first N successes that committed at all) are flown again as
tools/failure_gallery.py does, bit for bit. Then, for the k-th commitment of each, the same
flight with only that choice reversed, to WINDOW_S past it (`--whole`: to its end). A choice
is *wrong* when the flight as flown comes within a collision of a building in the WINDOW_S
after it and the reversed one does not, *right* the other way round; most are neither (both
ways clear). Beside each, the side the turn room would choose (controllers/turn_room.py, the
walls the beams saw in the last `--memory-s`, as `controller.commit_turn_room_choose_s` does).
Printed: one line a commitment, then the counts.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

from commit_room_truth import flown_again

from sim3d.controllers.logic import TURN_ROOM_TIE_M, LogicController
from sim3d.controllers.turn_room import TurnRoom
from sim3d.loop import fly
from sim3d.output.recorder import MemoryRecorder
from sim3d.studies.sweep_table import read_results

WINDOW_S = 8.0  # a choice's own consequence: a 40 deg turn's U-turn is 3.8 s at 10 m/s
CONTACT_M = 1.0  # a clearance this small is a collision (the airframe's radius is 0.71 m)
CLEARANCE_EVERY_TICKS = 5  # the recorder's exact clearance every 0.1 s (cheaper than each tick)


@contextmanager
def reversed_choice(k: int):
    """Within: the k-th commitment chosen (LogicController._choose) turns the other way; the
    context's list counts the choices made."""
    choose, made = LogicController._choose, []

    def flipped(self, *args, **kwargs):
        side = choose(self, *args, **kwargs)
        made.append(side)
        return -side if len(made) - 1 == k else side

    LogicController._choose = flipped
    try:
        yield made
    finally:
        LogicController._choose = choose


def closest_m(recorder: MemoryRecorder, t0_s: float, t1_s: float) -> float:
    """The least clearance (m) the recorder measured from t0_s to t1_s (inf if none)."""
    near = [
        c
        for s, c in zip(recorder.states, recorder.clearances_m, strict=True)
        if t0_s <= s.time_s <= t1_s and not math.isnan(c)
    ]
    return min(near, default=math.inf)


def room_sides(recorder: MemoryRecorder, starts: list[int], memory_s: float) -> list[float]:
    """The side (+1 right, -1 left, 0 a tie) the turn room would choose at each start tick,
    fed the beams' obstacle hits of the flight as flown (and its wind, if the law drifts it)."""
    cfg = recorder.config.controller
    room = TurnRoom(
        cfg.airspeed_cmd_mps, cfg.commit_bank_limit_rad, cfg.commit_turn_room_wind, memory_s
    )
    sides, wanted = [], set(starts)
    for i, (s, o) in enumerate(zip(recorder.states, recorder.outputs, strict=True)):
        hits = tuple(
            (b.x_level_m, b.y_level_m) if b.obstacle_m < math.inf else (math.inf,) * 2
            for b in (o.left, o.right)
        )
        north, east = float(s.pos_ned_m[0]), float(s.pos_ned_m[1])
        room.remember(s.time_s, hits, north, east, s.yaw_rad, s.vel_ned_mps)
        if i in wanted:
            course = math.atan2(float(s.vel_ned_mps[1]), float(s.vel_ned_mps[0]))
            left_m, right_m = room.clearance_m(north, east, course, s.yaw_rad)
            tie = not abs(left_m - right_m) >= TURN_ROOM_TIE_M
            sides.append(0.0 if tie else (1.0 if right_m > left_m else -1.0))
    return sides


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep", type=Path, help="a sweep folder (results.csv, sweep.json)")
    p.add_argument("--successes", type=int, default=0, help="also its first N that committed")
    p.add_argument("--memory-s", type=float, default=3.0, help="the turn room's memory (s)")
    p.add_argument("--whole", action="store_true", help="fly each reversed flight to its end")
    args = p.parse_args()
    sweep = json.loads((args.sweep / "sweep.json").read_text())
    rows = list(read_results(args.sweep / "results.csv"))
    committed = [r for r in rows if r.reached and any(
                 t > 0 for k, t in r.mode_time_s.items() if k.startswith("commit"))]  # fmt: skip
    counts = {"commitments": 0, "wrong": 0, "right": 0, "both collide": 0,
              "wrong, the room the other way": 0, "right, the room this way": 0,
              "the room disagrees": 0, "reversed reached": 0}  # fmt: skip
    for row in [r for r in rows if not r.reached] + committed[: args.successes]:
        scenario = flown_again(row, sweep)
        recorder = MemoryRecorder()
        recorder.clearance_every_ticks = CLEARANCE_EVERY_TICKS
        with reversed_choice(-1) as made:
            fly(scenario, recorder=recorder)
        committing = [o.mode.name.startswith("COMMIT") for o in recorder.outputs]
        starts = [i for i, c in enumerate(committing) if c and (i == 0 or not committing[i - 1])]
        assert len(starts) == len(made), "each choice begins one commitment"
        rooms = room_sides(recorder, starts, args.memory_s)
        for k, (i, side, room_side) in enumerate(zip(starts, made, rooms, strict=True)):
            t_s = recorder.states[i].time_s
            again = MemoryRecorder()
            again.clearance_every_ticks = CLEARANCE_EVERY_TICKS
            limit_s = None if args.whole else t_s + WINDOW_S + 0.1
            with reversed_choice(k):
                other = fly(replace(scenario, mission=replace(scenario.mission,
                            time_limit_s=limit_s or scenario.mission.time_limit_s)),
                            recorder=again)  # fmt: skip
            made_m = closest_m(recorder, t_s, t_s + WINDOW_S)
            other_m = closest_m(again, t_s, t_s + WINDOW_S)
            verdict = (
                "both collide" if made_m < CONTACT_M and other_m < CONTACT_M
                else "wrong" if made_m < CONTACT_M
                else "right" if other_m < CONTACT_M
                else ""
            )  # fmt: skip
            counts["commitments"] += 1
            counts["reversed reached"] += other.result.outcome.name == "REACHED"
            counts["the room disagrees"] += room_side == -side
            if verdict:
                counts[verdict] += 1
            counts["wrong, the room the other way"] += verdict == "wrong" and room_side == -side
            counts["right, the room this way"] += verdict == "right" and room_side != -side
            print(
                f"run {row.run} ({'reached' if row.reached else row.outcome}) choice {k}: "
                f"{'right' if side > 0 else 'left'} at {t_s:.1f} s; closest in {WINDOW_S:g} s "
                f"{made_m:.1f} m, reversed {other_m:.1f} m"
                + (f" (reversed: {other.result.outcome.name.lower()})" if args.whole else "")
                + f"; the room: {({1.0: 'right', -1.0: 'left'}).get(room_side, 'a tie')}"
                + (f"; {verdict}" if verdict else ""),
                flush=True,
            )
    print("; ".join(f"{k} {v}" for k, v in counts.items() if args.whole or k != "reversed reached"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
