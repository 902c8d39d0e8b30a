"""Study: which parts of the law earn their keep. The default controller (baseline) against
four ablations, paired over the same --runs unseen grid_a cities: frame transform off,
filtering off, logic policy "nearest" (default "sum"), the kinematic eq. 7 backend.

    python tools/study_ablations.py --runs 50 --out sweeps/ablations
"""

import sys

from study_common import study_main

ARGS = ["--city", "grid_a"]
for name in ("no_transform", "no_filter", "policy_nearest", "kinematic"):
    ARGS += ["--ablate", name]

if __name__ == "__main__":
    sys.exit(study_main("ablations", ARGS, 50, __doc__))
