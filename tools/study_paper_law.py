"""Study: success of the paper's law over unseen cities of the grid_a family.

The controller presets "paper" (Kownacki's parameters), "jsbsim_tuned" (the paper's law with
gains tuned for JSBSim), "robust" (the 2D variants of docs/variants.md) and "robust_3d" (the
default: robust with tilted beams and a 40 degree bank), over the same --runs unseen grid_a
cities (random free start/goal 600 +- 50 m apart, initial heading toward the goal). Presets
that are equal are flown once (the rows would be identical), and the script says so.

    python tools/study_paper_law.py --runs 200 --out sweeps/paper_law
"""

import dataclasses
import sys

from study_common import study_main

from sim3d.controllers.laws import preset

PRESETS = ("paper", "jsbsim_tuned", "robust", "robust_3d")

if __name__ == "__main__":
    names = PRESETS
    if "--presets" in sys.argv:  # e.g. --presets paper,robust (a subset, for a busy machine)
        i = sys.argv.index("--presets")
        names = tuple(sys.argv[i + 1].split(","))
        del sys.argv[i : i + 2]
    distinct: dict[str, str] = {}
    for name in names:
        key = repr(dataclasses.asdict(preset(name)))
        if key in distinct:
            print(f"preset {name} equals {distinct[key]}: flying {distinct[key]} only")
        else:
            distinct[key] = name
    args = ["--city", "grid_a", "--param", "controller_preset=" + ",".join(distinct.values())]
    sys.exit(study_main("paper_law", args, 200, __doc__))
