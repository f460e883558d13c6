"""Notebook hygiene: format, no stored outputs, one skeleton, exercises with checks, links."""

import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
NAME = re.compile(r"^(\d\d)([a-z]?)_[a-z0-9_]+\.ipynb$")


def load(path):
    return nbformat.read(path, as_version=nbformat.NO_CONVERT)


def test_there_are_notebooks():
    assert NOTEBOOKS, "notebooks/ holds no notebook"


def test_numbering_is_continuous():
    numbers = []
    for path in NOTEBOOKS:
        match = NAME.match(path.name)
        assert match, f"{path.name}: expected NN_name.ipynb (or NNa_name.ipynb for a series)"
        numbers.append(int(match.group(1)))
    present = sorted(set(numbers))
    # Section 8 (next steps) is a series of its own, 08a, 08b, ...; every other number appears once.
    expected = [n for n in range(present[0], present[-1] + 1) if n != 8 or 8 in present]
    assert present[0] == 0 and present == expected, f"notebook numbers {present} have a gap"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_format_and_no_outputs(path):
    nb = load(path)
    nbformat.validate(nb)
    assert (nb.nbformat, nb.nbformat_minor) >= (4, 5), "save as nbformat 4.5 (cells need ids)"
    assert nb.metadata.kernelspec.name == "python3"
    ids = [cell.id for cell in nb.cells]
    assert len(set(ids)) == len(ids), "cell ids must be unique"
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.outputs == [], f"cell {i} has stored outputs: clear them before committing"
            assert cell.execution_count is None, f"cell {i} has an execution count"
        assert not re.search(r"(/home/|/root/|/tmp/|/Users/|/work/|[A-Z]:\\\\)", cell.source), (
            f"cell {i} names an absolute path"
        )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_one_skeleton(path):
    nb = load(path)
    first = nb.cells[0]
    number = path.name[:3].rstrip("_")
    assert first.cell_type == "markdown" and first.source.startswith(f"# {number} · "), (
        f"the first cell must be the title '# {number} · ...'"
    )
    assert "you will be able to" in first.source.lower() or "objectives" in first.source.lower()
    headings = [line for c in nb.cells if c.cell_type == "markdown" for line in c.source.splitlines()]
    assert "## Summary" in headings, "every notebook ends with a '## Summary'"
    if not path.name.startswith("10_"):
        assert "## What's next" in headings, "every notebook points to the next one under '## What's next'"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_exercise_is_followed_by_its_check(path):
    nb = load(path)
    for i, cell in enumerate(nb.cells):
        meta = cell.metadata.get("nbgrader", {})
        if meta.get("solution"):
            assert "### BEGIN SOLUTION" in cell.source and "### END SOLUTION" in cell.source, f"cell {i}"
            after = nb.cells[i + 1] if i + 1 < len(nb.cells) else None
            assert after is not None and after.cell_type == "code", f"exercise in cell {i} has no check after it"
            assert after.metadata.get("nbgrader", {}).get("grade") is True, f"cell {i + 1} is not a check cell"
            assert re.search(r"\bcheck_\w+\(", after.source), f"cell {i + 1} does not call a check"
        elif "### BEGIN SOLUTION" in cell.source:
            pytest.fail(f"cell {i} has solution markers but no nbgrader solution metadata")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_links_between_notebooks_resolve(path):
    nb = load(path)
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for target in re.findall(r"\]\(([^)#\s]+\.ipynb)(?:#[^)]*)?\)", cell.source):
            assert (path.parent / target).is_file(), f"{path.name} links to {target}, which does not exist"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_imports_come_from_helpers_by_name(path):
    nb = load(path)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert "import *" not in cell.source, "no star imports"
            for module in re.findall(r"from (helpers\.\w+) import", cell.source):
                pytest.fail(f"import public names from helpers itself, not from {module}")
