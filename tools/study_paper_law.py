"""Study: success of the paper's law over unseen cities of the grid_a family.

The controller presets "paper" (Kownacki's parameters) and "jsbsim_tuned" (the default), over
the same --runs unseen grid_a cities (random free start/goal 600 +- 50 m apart, initial
heading toward the goal). When the two presets are equal (as they are until the controller is
tuned for JSBSim) only "paper" is flown and the script says so: the rows would be identical.

    python tools/study_paper_law.py --runs 200 --out sweeps/paper_law
"""

import dataclasses
import sys

from study_common import study_main

from sim3d.controllers.config import preset

if __name__ == "__main__":
    same = dataclasses.asdict(preset("paper")) == dataclasses.asdict(preset("jsbsim_tuned"))
    if same:
        print("presets paper and jsbsim_tuned are equal: flying paper only")
    presets = "paper" if same else "paper,jsbsim_tuned"
    args = ["--city", "grid_a", "--param", f"controller_preset={presets}"]
    sys.exit(study_main("paper_law", args, 200, __doc__))
