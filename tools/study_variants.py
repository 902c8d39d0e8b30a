"""Study (issue 10): the paper's law against the variants, over unseen cities of three families.

For each family (grid_a, irregular, dense) two resumable sweeps over the same unseen cities
(the same root seed, so run i is the same city, start and goal in both): `--part law` flies the
presets "paper" and "jsbsim_tuned" (the paper's law); `--part robust` flies "robust" (the
variants, the default) and "robust" with one variant at a time switched back off (ablations
no_commit, no_rate_horizon, no_return_delay); `--part presets` flies the three presets in one
sweep. 10 m/s, sensor noise and street clutter on.

    python tools/study_variants.py --family grid_a --part law --runs 500
    python tools/study_variants.py --family grid_a --part robust --runs 500
    python tools/study_report.py sweeps/variants_grid_a_law sweeps/variants_grid_a_robust

Each run is a plain `sim3d sweep` (printed first), so it can be rerun or resumed by hand.
"""

import sys

from study_common import study_main

FAMILIES = ("grid_a", "irregular", "dense")

if __name__ == "__main__":
    family = "grid_a"
    if "--family" in sys.argv:
        i = sys.argv.index("--family")
        family = sys.argv[i + 1]
        del sys.argv[i : i + 2]
    part = "robust"
    if "--part" in sys.argv:
        i = sys.argv.index("--part")
        part = sys.argv[i + 1]
        del sys.argv[i : i + 2]
    if family not in FAMILIES or part not in ("presets", "law", "robust"):
        sys.exit(
            f"--family {family} --part {part}: expected {', '.join(FAMILIES)} and "
            "presets|law|robust"
        )
    args = ["--city", family]
    if part == "presets":  # the paper's law and the default, in one sweep
        args += ["--param", "controller_preset=paper,jsbsim_tuned,robust"]
    elif part == "law":
        args += ["--param", "controller_preset=paper,jsbsim_tuned"]
    else:
        args += ["--controller_preset", "robust"]
        args += ["--ablate", "no_commit", "--ablate", "no_rate_horizon"]
        args += ["--ablate", "no_return_delay"]
    runs = 500 if family == "grid_a" else 200
    sys.exit(study_main(f"variants_{family}_{part}", args, runs, __doc__))
