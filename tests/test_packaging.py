"""The package installs and works from a built wheel in a fresh virtual environment, and the
editable install maps the top-level folders (cities/, controllers/, aircraft/) into `sim3d`.

The wheel is built with the build backend already installed (`--no-build-isolation`: no network),
so the test extra carries setuptools>=69 and wheel, the [build-system] requires.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
import tomllib
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# Run inside the fresh venv, from a temporary folder: reports where everything was found.
_PROBE = textwrap.dedent(
    """
    import json, sys
    import sim3d, sim3d.aircraft, sim3d.cities, sim3d.controllers
    from sim3d.cities.generate import generate_city
    from sim3d.cities.registry import load_preset, preset_names
    from sim3d.controller_presets import preset_names as controller_preset_names
    from sim3d.fdm import FlightStart, JSBSimFDM, aircraft_root, available_aircraft

    fdm = JSBSimFDM("twinstar")
    state = fdm.reset(FlightStart(0.0, 0.0, 50.0, 0.0, 10.0))
    fdm.step(60)
    city = generate_city(load_preset("paper_fig9"), 1)
    print(json.dumps({
        "files": {m.__name__: m.__file__ for m in
                  (sim3d, sim3d.aircraft, sim3d.cities, sim3d.controllers)},
        "aircraft_root": str(aircraft_root()),
        "aircraft": available_aircraft(),
        "presets": preset_names(),
        "controller_presets": controller_preset_names(),
        "altitude_m": fdm.state().altitude_m,
        "start_airspeed_mps": state.airspeed_mps,
        "buildings": len(city.buildings),
        "sys_path": sys.path,
    }))
    """
)


def _clean_env() -> dict[str, str]:
    """This environment without anything that would put the checkout on the venv's path."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PYTHONNOUSERSITE"] = "1"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    env["PIP_NO_INDEX"] = "1"  # --no-deps installs need no index; never reach for one
    return env


def _make_venv(folder: Path) -> Path:
    """A venv that sees this test's dependencies without downloading any; returns its python.

    `--system-site-packages` exposes the base interpreter's site-packages. When the tests run
    inside a venv themselves (.ci/run), the dependencies live in *that* venv instead, so its
    site-packages folders are appended through a .pth file of plain paths. Plain path lines do
    not execute the .pth files inside those folders, so an editable finder there is not
    installed in the new venv at all.
    """
    venv.EnvBuilder(system_site_packages=True, with_pip=False, symlinks=True).create(folder)
    python = folder / "bin" / "python"
    site_packages = Path(
        sysconfig.get_path("purelib", vars={"base": str(folder), "platbase": str(folder)})
    )
    if sys.prefix != sys.base_prefix:
        outer = [sysconfig.get_path("purelib"), sysconfig.get_path("platlib")]
        (site_packages / "_sim3d_test_outer_env.pth").write_text("\n".join(dict.fromkeys(outer)))
    return python


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    result = subprocess.run(
        args, cwd=cwd, env=_clean_env(), capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, f"{' '.join(map(str, args))}\n{result.stdout}\n{result.stderr}"
    return result


def _source_copy(target: Path) -> Path:
    """The files the wheel is built from, copied out of the checkout.

    setuptools builds in the project's own build/ folder, whose leftovers (a module deleted
    since) would end up in the wheel; a copy builds clean and leaves the checkout untouched.
    """
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    folders = set(project["tool"]["setuptools"]["package-dir"].values())
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for folder in folders:
        shutil.copytree(ROOT / folder, target / folder, ignore=ignore)
    for name in ("pyproject.toml", project["project"]["readme"]):
        shutil.copy2(ROOT / name, target / name)
    return target


def _site_packages(python: Path, cwd: Path) -> Path:
    code = "import sysconfig; print(sysconfig.get_path('purelib'))"
    return Path(_run([str(python), "-c", code], cwd).stdout.strip()).resolve()


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory) -> tuple[Path, Path, Path]:
    """(venv python, its site-packages, a scratch folder outside the repo) with the wheel in."""
    base = tmp_path_factory.mktemp("packaging")
    dist, scratch = base / "dist", base / "scratch"
    scratch.mkdir()
    pip_wheel = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation"]
    _run([*pip_wheel, "-q", "-w", str(dist), str(_source_copy(base / "src"))], scratch)
    (wheel,) = dist.glob("sim3d-*.whl")
    python = _make_venv(base / "venv")
    # --ignore-installed: the system site-packages may already hold sim3d (the editable
    # install, same version); pip would otherwise call the wheel "already installed".
    pip_install = [str(python), "-m", "pip", "install", "-q", "--no-deps", "--ignore-installed"]
    _run([*pip_install, str(wheel)], scratch)
    return python, _site_packages(python, scratch), scratch


def test_wheel_install_works_from_its_own_site_packages(wheel_venv):
    python, site_packages, scratch = wheel_venv
    report = json.loads(_run([str(python), "-c", _PROBE], scratch).stdout)
    # The system site-packages may hold an editable sim3d (a meta-path finder pointing at the
    # checkout), but that finder is appended after the ordinary path finder, and the venv's own
    # site-packages comes first on sys.path: the wheel's copy must be what was imported.
    for name, file in report["files"].items():
        path = Path(file).resolve()
        assert path.is_relative_to(site_packages), f"{name} imported from {path}"
        assert not path.is_relative_to(ROOT), f"{name} imported from the checkout: {path}"
    assert Path(report["aircraft_root"]).resolve().is_relative_to(site_packages)
    assert report["aircraft"] == ["twinstar"]
    assert {"grid_a", "paper_fig9"} <= set(report["presets"])
    shipped_presets = {p.stem for p in (ROOT / "controllers" / "presets").glob("*.toml")}
    assert {"robust_3d", *shipped_presets} <= set(report["controller_presets"])
    assert abs(report["altitude_m"] - 50.0) < 2.0  # JSBSim flew, engines and autopilot loaded
    assert abs(report["start_airspeed_mps"] - 10.0) < 0.1
    assert report["buildings"] > 0


def test_wheel_ships_every_aircraft_and_preset_data_file(wheel_venv):
    _, site_packages, _ = wheel_venv
    shipped = {
        p.relative_to(site_packages / "sim3d").as_posix()
        for p in (site_packages / "sim3d").rglob("*")
        if p.suffix in (".xml", ".toml")
    }
    in_repo = {
        f"{folder}/{p.relative_to(ROOT / folder).as_posix()}"
        for folder in ("aircraft", "cities", "controllers")
        for p in (ROOT / folder).rglob("*")
        if p.suffix in (".xml", ".toml")
    }
    assert "aircraft/twinstar/Engines/prop_5x5.xml" in shipped
    assert shipped == in_repo


def test_wheel_console_script_lists_cities(wheel_venv):
    python, _, scratch = wheel_venv
    script = python.parent / "sim3d"
    assert script.is_file()
    out = _run([str(script), "city", "list"], scratch).stdout
    assert "grid_a" in out and "paper_fig9" in out


_EDITABLE_PROBE = textwrap.dedent(
    """
    import json
    from importlib import metadata
    import sim3d, sim3d.aircraft, sim3d.cities, sim3d.controllers
    from sim3d.fdm import aircraft_root

    dist = metadata.distribution("sim3d")
    print(json.dumps({
        "files": {m.__name__: m.__file__ for m in
                  (sim3d, sim3d.aircraft, sim3d.cities, sim3d.controllers)},
        "aircraft_root": str(aircraft_root()),
        "dist_at": str(dist.locate_file("")),
        "direct_url": json.loads(dist.read_text("direct_url.json")),
    }))
    """
)


def test_editable_install_maps_top_level_folders(tmp_path):
    """A fresh editable install (what the README's test command makes) maps each top-level
    folder into the one import name: sim3d.cities is cities/, and so on."""
    python = _make_venv(tmp_path / "venv")
    pip_install = [str(python), "-m", "pip", "install", "-q", "--no-deps", "--ignore-installed"]
    _run([*pip_install, "--no-build-isolation", "-e", str(ROOT)], tmp_path)
    report = json.loads(_run([str(python), "-c", _EDITABLE_PROBE], tmp_path).stdout)
    # The distribution found is the venv's own editable one (PEP 610 direct_url.json), not an
    # editable install that the system site-packages may hold.
    assert Path(report["dist_at"]).resolve() == _site_packages(python, tmp_path)
    assert report["direct_url"]["dir_info"] == {"editable": True}
    assert Path(report["direct_url"]["url"].removeprefix("file://")).resolve() == ROOT
    files = {name: Path(file).resolve() for name, file in report["files"].items()}
    assert files == {
        "sim3d": ROOT / "sim3d" / "__init__.py",
        "sim3d.cities": ROOT / "cities" / "__init__.py",
        "sim3d.controllers": ROOT / "controllers" / "__init__.py",
        "sim3d.aircraft": ROOT / "aircraft" / "__init__.py",
    }
    assert Path(report["aircraft_root"]).resolve() == ROOT / "aircraft"
