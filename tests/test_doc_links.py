"""Every relative link and every § reference in the README and docs/ resolves in the repository."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: ``[text](target)`` and ``![alt](target)``, the target up to a space or the closing bracket.
LINK = re.compile(r"!?\[(?P<text>[^\]]*)\]\((?P<target>[^)\s]+)(?:\s+\"[^\"]*\")?\)")
#: ``§3``, maybe after the page it is in: ``method.md §9``, ``docs/method.md §1``.
SECTION = re.compile(r"(?:(?P<page>[\w./-]+\.md)\]?\)?\s*)?§\s?(?P<number>\d+)")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*$", re.M)


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"`|\*|_(?=\W)|(?<=\W)_", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    seen: dict[str, int] = {}
    found = set()
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    for heading in HEADING.findall(text):
        base = slug(heading)
        count = seen.get(base, 0)
        seen[base] = count + 1
        found.add(base if count == 0 else f"{base}-{count}")
    return found


def prose(page: Path) -> str:
    """The page without its code blocks (commands and code are not links)."""
    return re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)


def resolve(page: Path, target: str) -> Path:
    path = (page.parent / target).resolve()
    if not path.exists() and not target.startswith("."):
        path = (ROOT / target).resolve()  # `docs/method.md §9` written from anywhere
    return path


def relative_links():
    for page in PAGES:
        for match in LINK.finditer(prose(page)):
            target = match.group("target")
            if re.match(r"[a-z]+:", target):  # https:, mailto:: not the repository's
                continue
            yield page, target


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_no_page_points_outside_the_repository(page):
    text = page.read_text(encoding="utf-8")
    assert "ALGORITHM.md" not in text and "shared/" not in text, page.name


def test_every_relative_link_resolves_inside_the_repository():
    links = list(relative_links())
    assert len(links) > 30
    broken = []
    for page, target in links:
        path_part, _, anchor = target.partition("#")
        path = resolve(page, path_part) if path_part else page
        if not path.exists() or ROOT not in (path, *path.parents):
            broken.append(f"{page.name}: {target} (no such file in the repository)")
        elif anchor and path.suffix == ".md" and anchor not in anchors(path):
            broken.append(f"{page.name}: {target} (no heading #{anchor})")
    assert broken == []


def test_every_section_reference_names_a_numbered_heading():
    references = 0
    broken = []
    for page in PAGES:
        for match in SECTION.finditer(prose(page)):
            references += 1
            target = page if match.group("page") is None else resolve(page, match.group("page"))
            number = match.group("number")
            if not target.exists() or ROOT not in target.parents:
                broken.append(f"{page.name}: {match.group(0)} (no such page)")
                continue
            headings = HEADING.findall(prose(target))
            if not any(re.match(rf"(§\s?)?{number}[.\s]", h) for h in headings):
                broken.append(f"{page.name}: {match.group(0)} (no section {number} there)")
    assert references >= 10
    assert broken == []


def test_the_checker_catches_a_reference_to_a_missing_file(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("See ALGORITHM.md §2 and [the spec](../nowhere.md).\n")
    match = SECTION.search(prose(page))
    assert match.group("page") == "ALGORITHM.md" and match.group("number") == "2"
    assert not resolve(page, "ALGORITHM.md").exists()
    assert [m.group("target") for m in LINK.finditer(prose(page))] == ["../nowhere.md"]
    assert slug("9. The reference program") == "9-the-reference-program"
    assert slug("`arrived` and `fleet_arrived`") == "arrived-and-fleet_arrived"


def documented_imports():
    """Every ``from usv_drake… import …`` of a Python code block in the README and docs/."""
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for block in re.findall(r"```python\n(.*?)```", text, re.S):
            for match in re.finditer(r"^from (usv_drake[\w.]*) import ([^\n(]+)$", block, re.M):
                names = [n.strip().split(" as ")[0] for n in match.group(2).split(",")]
                yield page, match.group(1), [n for n in names if n]


def test_every_documented_import_exists():
    import importlib

    imports = list(documented_imports())
    assert len(imports) >= 5
    missing = []
    for page, module_name, names in imports:
        module = importlib.import_module(module_name)
        missing += [f"{page.name}: {module_name}.{n}" for n in names if not hasattr(module, n)]
    assert missing == []
