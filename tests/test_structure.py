"""The house's rules, checked on the code itself: each heavy engine imported in one place,
few modules at sim3d's top, none too long (docs/architecture.md)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SIM3D = ROOT / "sim3d"

# engine -> the only sim3d modules that may import it
ENGINES = {
    "embreex": {"sim3d/environment/embree_rays.py"},
    "jsbsim": {"sim3d/vehicle/jsbsim.py"},
    "pybullet": {"sim3d/environment/world.py"},
    "rerun": {"sim3d/output/rerun_recorder.py", "sim3d/output/rerun_layout.py",
              "sim3d/output/rerun_scene.py", "sim3d/output/rrd_file.py"},
    "rerun_bindings": {"sim3d/output/rerun_recorder.py"},
}  # fmt: skip


def _imported_roots(path: Path) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split(".")[0])
    return roots


@pytest.mark.parametrize("engine", sorted(ENGINES))
def test_each_engine_is_imported_in_its_own_module_only(engine):
    importers = {
        p.relative_to(ROOT).as_posix() for p in SIM3D.rglob("*.py") if engine in _imported_roots(p)
    }
    assert importers == ENGINES[engine]


def test_sim3d_top_holds_only_the_shared_leaves():
    top = sorted(p.name for p in SIM3D.glob("*.py") if p.name != "__init__.py")
    assert len(top) <= 9, top  # the seven leaves of docs/architecture.md, kernels.py, loop.py
    packages = sorted(p.name for p in SIM3D.iterdir() if (p / "__init__.py").is_file())
    assert packages == [
        "cli", "config", "environment", "envs", "output", "sensors", "studies", "vehicle",
    ]  # fmt: skip


def test_no_module_is_too_long_to_read():
    long = {
        p.relative_to(ROOT).as_posix(): n
        for p in (
            *SIM3D.rglob("*.py"),
            *(ROOT / "controllers").rglob("*.py"),
            *(ROOT / "cities").rglob("*.py"),
        )
        if (n := len(p.read_text().splitlines())) > 420
    }
    assert not long, long
