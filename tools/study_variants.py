"""Study (issue 10): the paper's law against the variants, over unseen cities of three families.

For each family (grid_a, irregular, dense) two resumable sweeps over the same unseen cities
(the same root seed, so run i is the same city, start and goal in both): `--part law` flies the
presets "paper" and "jsbsim_tuned" (the paper's law); `--part robust` flies "robust" (the 2D
variants) and "robust" with one variant at a time switched back off (ablations no_commit,
no_rate_horizon, no_return_delay); `--part robust_3d` flies "robust_3d" (the default) and its
own additions switched back (no_depression, bank_30, and no_commit, no_rate_horizon);
`--part presets` flies every preset in one sweep (`--presets a,b` for a subset). 10 m/s,
sensor noise and street clutter on.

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
    presets = "paper,jsbsim_tuned,robust,robust_3d"
    if "--presets" in sys.argv:
        i = sys.argv.index("--presets")
        presets = sys.argv[i + 1]
        del sys.argv[i : i + 2]
    parts = ("presets", "law", "robust", "robust_3d")
    if family not in FAMILIES or part not in parts:
        sys.exit(
            f"--family {family} --part {part}: expected {', '.join(FAMILIES)} and "
            + "|".join(parts)
        )
    args = ["--city", family]
    if part == "presets":  # the paper's law and the variants, in one sweep
        args += ["--param", f"controller_preset={presets}"]
    elif part == "law":
        args += ["--param", "controller_preset=paper,jsbsim_tuned"]
    elif part == "robust":
        args += ["--controller_preset", "robust"]
        args += ["--ablate", "no_commit", "--ablate", "no_rate_horizon"]
        args += ["--ablate", "no_return_delay"]
    else:
        args += ["--controller_preset", "robust_3d"]
        args += ["--ablate", "no_depression", "--ablate", "bank_30"]
        args += ["--ablate", "no_commit", "--ablate", "no_rate_horizon"]
    runs = 500 if family == "grid_a" else 200
    sys.exit(study_main(f"variants_{family}_{part}", args, runs, __doc__))
