"""The docs' results tables are what the committed rows give (tools/docs_tables.py): no table
is copied by hand, none drifts from the rows behind it, and every sweep behind the docs
records the code that flew it (or is named as flown before provenance was recorded). And a
citation of a docs section (`docs/variants.md, "A roof the bank moves"`) names one that is
there, so a renamed or moved section cannot leave code pointing at nothing."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _docs_tables():
    spec = importlib.util.spec_from_file_location("docs_tables", ROOT / "tools" / "docs_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_generated_table_matches_the_committed_rows():
    stale = _docs_tables().stale_blocks()
    assert not stale, f"rerun python tools/docs_tables.py: {stale}"


def test_a_hand_edit_of_a_generated_table_is_caught(tmp_path):
    tables = _docs_tables()
    (page, name), _ = next(iter(tables.BLOCKS.items()))
    for p, _n in tables.BLOCKS:
        target = tmp_path / p
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text((ROOT / p).read_text())
    edited = (
        (tmp_path / page).read_text().replace(f"<!-- {name}:end -->", f"x\n<!-- {name}:end -->")
    )
    (tmp_path / page).write_text(edited)
    assert tables.stale_blocks(tmp_path) == [f"{page}: {name}"]


@pytest.mark.parametrize(
    "folder",
    sorted(p.parent for p in (ROOT / "docs" / "data").rglob("sweep.json")),
    ids=lambda p: p.relative_to(ROOT / "docs" / "data").as_posix(),
)
def test_every_committed_sweep_names_its_code_unless_it_is_the_record_of_older_code(folder):
    code = json.loads((folder / "sweep.json").read_text()).get("code")
    if code is None:  # the record of robust_3d's choice, or a sweep the docs call older code
        rel = folder.relative_to(ROOT / "docs" / "data").as_posix()
        assert folder.parent.name == "explore_3d" or rel in _docs_tables().NOT_REMEASURED, folder
        return
    assert len(code["source_sha256"]) == 64
    assert code["commit"] and len(code["commit"]) == 40
    assert code["dirty"] is False, f"{folder}: flown by uncommitted code"


# `name.md, "Title"`, `name.md), "Title"` (after a link) or `name.md "Title"`; a title may end
# in "..." (a prefix) and wrap over lines and comment leaders, which _flat joins.
CITATION = re.compile(r'([a-z_]+)\.md(?:\]\([^)]*\))?(?:\)?, | )"([^"]+)"')
SOURCES = ("README.md", "docs", "sim3d", "controllers", "tools", "tests", "aircraft", "cities")


def _flat(text: str) -> str:
    return re.sub(r'\s*\n\s*(?:#+ |"""|# )?\s*', " ", text)


def _citations(text: str) -> list[tuple[str, str]]:
    found = CITATION.findall(_flat(text))
    return [(name, title.removesuffix("...").strip()) for name, title in found]


def _has_section(page: str, title: str) -> bool:
    """A heading that starts with `title`, or a paragraph whose bold lead does."""
    heads = [line.lstrip("#").strip() for line in page.splitlines() if line.startswith("#")]
    return any(h.startswith(title) for h in heads) or f"**{title}" in _flat(page)


def test_every_cited_docs_section_is_there():
    pages = {p.stem: p.read_text() for p in (ROOT / "docs").glob("*.md")}
    # (this file's own examples, below, are made to fail)
    files = [ROOT / "README.md"] + [
        p
        for top in SOURCES[1:]
        for p in sorted((ROOT / top).rglob("*"))
        if p.suffix in (".py", ".md", ".toml", ".xml") and p != Path(__file__)
    ]
    cited, missing = 0, []
    for path in files:
        for name, title in _citations(path.read_text()):
            if name in pages:
                cited += 1
                if not _has_section(pages[name], title):
                    missing.append(f"{path.relative_to(ROOT)}: docs/{name}.md, {title!r}")
    assert cited > 50  # the pattern still finds the citations
    assert not missing, "no such section: " + "; ".join(missing)


def test_a_citation_of_a_missing_section_is_caught():
    page = "## What is flown\n\ntext\n\n**A roof the bank\nmoves** (issue 18).\n"
    source = '# the rule (docs/sweeps.md, "What is\n# flown"; variants.md, "A roof the ...")'
    assert _citations(source) == [("sweeps", "What is flown"), ("variants", "A roof the")]
    assert _has_section(page, "What is flown") and _has_section(page, "A roof the bank moves")
    assert not _has_section(page, "What is left")
    assert _citations('(docs/variants.md)\n    "no_commit": 1') == []  # not a citation
