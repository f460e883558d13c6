"""Student copies of the notebooks, generated mechanically from the solution notebooks.

The notebooks in ``notebooks/`` are the instructor's version: every exercise has its solution
between nbgrader's markers::

    ### BEGIN SOLUTION
    return float(np.dot(values, probabilities))
    ### END SOLUTION

``make student`` (``python -m helpers student``) writes ``student/``, where each such block is
replaced by::

    # YOUR CODE HERE
    raise NotImplementedError()

at the same indentation, and every output and execution count is cleared. The cell metadata is
nbgrader's own (``solution``, ``grade``, ``grade_id``, ``locked``), so an instructor who uses
nbgrader can also take the notebooks as they are.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat

__all__ = ["BEGIN", "END", "STUB", "strip_solutions", "student_notebook", "write_student_copies"]

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
STUB = ("# YOUR CODE HERE", "raise NotImplementedError()")

_BLOCK = re.compile(r"^([ \t]*)### BEGIN SOLUTION[ \t]*\n.*?^[ \t]*### END SOLUTION[ \t]*$", re.M | re.S)


def strip_solutions(source: str) -> str:
    """Replace every solution block in ``source`` by the stub, keeping its indentation."""
    if source.count(BEGIN) != source.count(END):
        raise ValueError(f"unbalanced solution markers in:\n{source}")
    return _BLOCK.sub(lambda m: f"{m.group(1)}{STUB[0]}\n{m.group(1)}{STUB[1]}", source)


def student_notebook(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """A copy of ``notebook`` with solutions stubbed out and all outputs cleared."""
    copy = nbformat.from_dict(notebook)
    for cell in copy.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
            if BEGIN in cell.source:
                cell.source = strip_solutions(cell.source)
    return copy


def write_student_copies(source_dir: str | Path = "notebooks", out_dir: str | Path = "student") -> list[Path]:
    """Write the student copy of every notebook in ``source_dir`` into ``out_dir``."""
    source_dir, out_dir = Path(source_dir), Path(out_dir)
    notebooks = sorted(source_dir.glob("*.ipynb"))
    if not notebooks:
        raise FileNotFoundError(f"no notebooks found in {source_dir}")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in notebooks:
        nb = nbformat.read(path, as_version=4)
        target = out_dir / path.name
        nbformat.write(student_notebook(nb), target)
        written.append(target)
    return written
