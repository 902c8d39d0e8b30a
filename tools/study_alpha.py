"""Study: success against the beams' gap angle alpha (sensor.alpha_deg), grid_a cities.

Eq. 1 of the paper, alpha = 2 atan(W / (2 D)), with W = 40 m (grid_a's street width) and
D = D_safe = 50 m predicts about 44 deg: wider and, flying down a street's centre, both beams
reach the side walls within D_safe (false alarms); narrower and thin obstacles slip between
the beams until too late.

    python tools/study_alpha.py --runs 60 --out sweeps/alpha
"""

import sys

from study_common import study_main

ARGS = ["--city", "grid_a", "--param", "alpha_deg=15,30,44,60,75"]

if __name__ == "__main__":
    sys.exit(study_main("alpha", ARGS, 60, __doc__))
