"""The package installs and works from a built wheel in a fresh virtual environment, as a user
installs it, and the editable install maps the top-level folders (cities/, controllers/,
aircraft/) into `sim3d`.

The fresh venv sees nothing of this environment but what the wheel declares: its own
site-packages holds the wheel and, for each distribution in the closure of the wheel's
`Requires-Dist`, links to that distribution's installed files (no download, no network), and
pip installs the wheel *with* its dependency check. So an import the wheel does not declare
fails here, and a dependency that looks for its data beside its own site-packages (JSBSim's
default root directory) finds it, as in a user's install. The wheel is built with the build
backend already installed (`--no-build-isolation`), so the test extra carries setuptools>=69
and wheel, the [build-system] requires.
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
import zipfile
from email.parser import Parser
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]

# Run inside the fresh venv, from a temporary folder: reports where everything was found.
_PROBE = textwrap.dedent(
    """
    import json, sys
    import sim3d, sim3d.aircraft, sim3d.cities, sim3d.controllers, sim3d.kernels
    from sim3d.cities.generate import generate_city
    from sim3d.cities.registry import load_preset, preset_names
    from sim3d.config.controller_presets import preset_names as controller_preset_names
    from sim3d.vehicle.jsbsim import JSBSimFDM, aircraft_root, available_aircraft
    from sim3d.vehicle.model import FlightStart
    from sim3d.studies.provenance import code_identity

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
        "code": code_identity(),
        "kernels": sim3d.kernels.KERNELS is not None,
        "sys_path": sys.path,
    }))
    """
)


def _clean_env() -> dict[str, str]:
    """This environment without anything that would put the checkout on the venv's path."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PYTHONNOUSERSITE"] = "1"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    env["PIP_NO_INDEX"] = "1"  # everything is installed already; never reach for an index
    return env


def _requirements(requires: list[str] | None) -> list[Requirement]:
    """The unconditional requirements (no extra) whose markers hold here."""
    out = []
    for text in requires or ():
        req = Requirement(text)
        if req.marker is None or req.marker.evaluate({"extra": ""}):
            out.append(req)
    return out


def _closure(requires: list[str]) -> list[metadata.Distribution]:
    """The installed distributions that `requires` needs, transitively."""
    seen: dict[str, metadata.Distribution] = {}
    todo = _requirements(requires)
    while todo:
        req = todo.pop()
        name = canonicalize_name(req.name)
        if name in seen:
            continue
        dist = metadata.distribution(req.name)  # PackageNotFoundError: not installed here
        assert dist.version in req.specifier or not req.specifier, (req, dist.version)
        seen[name] = dist
        todo += _requirements(dist.requires)
    return list(seen.values())


def _link_installed(dist: metadata.Distribution, site_packages: Path) -> None:
    """Link the top-level entries of `dist`'s installed files into `site_packages`."""
    tops = {f.parts[0] for f in dist.files or () if f.parts[0] != ".."}
    for top in tops:
        source = Path(dist.locate_file(top))
        target = site_packages / top
        if source.exists() and not target.exists():
            target.symlink_to(source, target_is_directory=source.is_dir())


def _make_venv(folder: Path, requires: list[str]) -> Path:
    """A venv of its own (no system site-packages) in which the distributions `requires`
    needs are installed, by links to their files here; returns its python."""
    venv.EnvBuilder(system_site_packages=False, with_pip=False, symlinks=True).create(folder)
    python = folder / "bin" / "python"
    site_packages = Path(
        sysconfig.get_path("purelib", vars={"base": str(folder), "platbase": str(folder)})
    )
    for dist in _closure(requires):
        _link_installed(dist, site_packages)
    return python


def _pip(python: Path) -> list[str]:
    """This environment's pip, installing into `python`'s environment."""
    return [sys.executable, "-m", "pip", "--python", str(python)]


def _wheel_requires(wheel: Path) -> list[str]:
    with zipfile.ZipFile(wheel) as z:
        name = next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))
        meta = Parser().parsestr(z.read(name).decode())
    return meta.get_all("Requires-Dist") or []


def _run(args: list[str], cwd: Path, code: int = 0) -> subprocess.CompletedProcess:
    result = subprocess.run(
        args, cwd=cwd, env=_clean_env(), capture_output=True, text=True, timeout=300
    )
    message = f"{' '.join(map(str, args))}\n{result.stdout}\n{result.stderr}"
    assert result.returncode == code, message
    return result


def _source_copy(target: Path) -> Path:
    """The files the wheel is built from, copied out of the checkout.

    setuptools builds in the project's own build/ folder, whose leftovers (a module deleted
    since) would end up in the wheel; a copy builds clean and leaves the checkout untouched.
    """
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    folders = set(project["tool"]["setuptools"]["package-dir"].values())
    # A kernel built in place (*.so) must not ride along: the wheel compiles its own.
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.so")
    for folder in folders:
        shutil.copytree(ROOT / folder, target / folder, ignore=ignore)
    for name in ("pyproject.toml", "setup.py", project["project"]["readme"]):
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
    python = _make_venv(base / "venv", _wheel_requires(wheel))
    # With its dependencies checked (no --no-deps): pip must find every declared requirement
    # installed, or it would look for it in an index (none is allowed) and fail.
    _run([*_pip(python), "install", "-q", str(wheel)], scratch)
    return python, _site_packages(python, scratch), scratch


def test_wheel_install_works_from_its_own_site_packages(wheel_venv):
    python, site_packages, scratch = wheel_venv
    report = json.loads(_run([str(python), "-c", _PROBE], scratch).stdout)
    # Nothing of this environment is on the venv's path: only its own site-packages, and the
    # interpreter's standard library.
    outer = {Path(p).resolve() for p in (sysconfig.get_path("purelib"), sys.prefix)}
    for entry in map(Path, report["sys_path"]):
        assert not any(entry.resolve().is_relative_to(o) for o in outer), entry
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
    assert report["kernels"], "the wheel's compiled kernels (sim3d/_kernels.c) did not build"
    # The installed copy is the same code as the checkout: a sweep's fingerprint names it.
    from sim3d.studies.provenance import code_identity

    assert report["code"]["source_sha256"] == code_identity()["source_sha256"]
    assert report["code"]["commit"] is None  # a wheel is no checkout


def test_the_installed_console_script_flies_a_mission(wheel_venv):
    """The README's main job, from the wheel: `sim3d fly` flies the default law in JSBSim
    through a city in PyBullet (5 s of it) and reports the outcome."""
    python, _, scratch = wheel_venv
    summary = scratch / "fly.json"
    argv = [str(python.parent / "sim3d"), "fly", "--city", "grid_a", "--no-record", "--quiet"]
    argv += ["--mission.time_limit_s", "5", "--summary", str(summary), "--force"]
    _run(argv, scratch, code=4)  # the exit code of a timeout
    flown = json.loads(summary.read_text())
    assert flown["outcome"] == "timeout"
    assert flown["time_s"] == pytest.approx(5.0, abs=0.05)
    assert flown["path_length_m"] == pytest.approx(50.0, abs=3.0)  # 10 m/s for 5 s


def test_it_flies_where_jsbsims_own_data_folder_cannot_be_found(wheel_venv, tmp_path):
    """Reached through a path entry instead of site-packages (a `pip install --target` folder,
    PYTHONPATH, a zip), JSBSim cannot find its default root directory ("Can't find the default
    root directory"); sim3d gives it its own aircraft folder, so it flies anyway."""
    _, site_packages, scratch = wheel_venv
    python = tmp_path / "bare" / "bin" / "python"
    venv.EnvBuilder(system_site_packages=False, with_pip=False, symlinks=True).create(
        tmp_path / "bare"
    )
    code = "import sys; sys.path.append(sys.argv[1]); import jsbsim; jsbsim.get_default_root_dir()"
    lost = subprocess.run(
        [str(python), "-c", code, str(site_packages)], env=_clean_env(), capture_output=True
    )
    assert b"Can't find the default root directory" in lost.stderr  # the layout is the one
    fly = (
        "import sys; sys.path.append(sys.argv[1]);"
        "from sim3d.vehicle.jsbsim import JSBSimFDM; from sim3d.vehicle.model import FlightStart;"
        "f = JSBSimFDM(); f.reset(FlightStart(0.0, 0.0, 50.0, 0.0, 10.0)); f.step(60);"
        "print(f.state().altitude_m)"
    )
    altitude_m = float(_run([str(python), "-c", fly, str(site_packages)], scratch).stdout)
    assert altitude_m == pytest.approx(50.0, abs=2.0)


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
    from sim3d.vehicle.jsbsim import aircraft_root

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
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    build = project["build-system"]["requires"]  # built here, without isolation
    python = _make_venv(tmp_path / "venv", [*project["project"]["dependencies"], *build])
    _run([*_pip(python), "install", "-q", "--no-build-isolation", "-e", str(ROOT)], tmp_path)
    report = json.loads(_run([str(python), "-c", _EDITABLE_PROBE], tmp_path).stdout)
    # The distribution found is the venv's own editable one (PEP 610 direct_url.json).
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
