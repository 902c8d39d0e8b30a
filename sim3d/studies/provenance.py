"""Which code made a result: the package version, a fingerprint of its installed source and
data, and the git commit when it runs from a checkout.

A sweep writes this into its `sweep.json`, so every number in the docs can be traced to the
code that flew it, and a resumed sweep refuses to mix rows flown by different code. The
fingerprint (SHA-256 over every shipped .py, .xml and .toml file, by path and content) works
for a wheel as well as a checkout; the commit alone would say nothing of uncommitted edits.
"""

from __future__ import annotations

import hashlib
import subprocess
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import sim3d

# The installed packages whose files decide a flight (the top-level folders map into sim3d).
_PACKAGES = ("sim3d", "sim3d.aircraft", "sim3d.cities", "sim3d.controllers")
_SUFFIXES = (".py", ".xml", ".toml", ".c")  # .c: the compiled kernels' source


@cache
def code_identity() -> dict[str, Any]:
    """{"version", "source_sha256", "commit", "dirty"}; commit and dirty are None outside a
    git checkout (a wheel install)."""
    commit, dirty = _git_state()
    return {
        "version": sim3d.__version__,
        "source_sha256": _source_fingerprint(),
        "commit": commit,
        "dirty": dirty,
    }


def _source_fingerprint() -> str:
    """SHA-256 over (package, relative path, content) of every shipped source and data file:
    the same for a wheel (the data packages inside sim3d/) and a checkout (beside it)."""
    roots = {package: Path(str(resources.files(package))).resolve() for package in _PACKAGES}
    digest = hashlib.sha256()
    for package, root in roots.items():
        others = [r for name, r in roots.items() if name != package and r.is_relative_to(root)]
        files = sorted(
            p for p in root.rglob("*")
            if p.suffix in _SUFFIXES and "__pycache__" not in p.parts
            and not any(p.is_relative_to(other) for other in others)
        )  # fmt: skip
        for path in files:
            digest.update(f"{package}/{path.relative_to(root).as_posix()}\0".encode())
            digest.update(path.read_bytes())
            digest.update(b"\0")
    return digest.hexdigest()


def _git_state() -> tuple[str | None, bool | None]:
    """(HEAD commit, whether the package's folders have uncommitted changes), or (None, None)
    if sim3d does not run from a git checkout of this project."""
    here = Path(sim3d.__file__).resolve().parent
    top = _git(here, "rev-parse", "--show-toplevel")
    if top is None or (Path(top) / "sim3d" / "__init__.py").resolve() != here / "__init__.py":
        return None, None
    commit = _git(here, "rev-parse", "HEAD")
    status = _git(
        Path(top), "status", "--porcelain", "--untracked-files=no", "--",
        "sim3d", "aircraft", "cities", "controllers", "pyproject.toml",
    )  # fmt: skip
    return commit, (None if status is None else bool(status))


def _git(cwd: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", *args], cwd=cwd, capture_output=True, text=True, timeout=10, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None
