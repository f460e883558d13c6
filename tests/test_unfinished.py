"""An unfinished exercise shows as one plain line wherever it is called, not as a traceback."""

import linecache

import nbformat
import pytest
from IPython.core.interactiveshell import InteractiveShell
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

from helpers import _unfinished
from helpers.checks import not_written_yet


class Shell:
    """Just enough of IPython's shell: its own set_custom_exc, and the two ways it shows an error."""

    set_custom_exc = InteractiveShell.set_custom_exc

    def __init__(self):
        self.custom_exceptions = ()
        self.CustomTB = None
        self.user_global_ns = {}
        self.shown = []

    def _showtraceback(self, etype, value, stb):
        self.shown.append(stb)

    def showtraceback(self, exc_tuple=None, tb_offset=None):
        self.shown.append(["full traceback of", exc_tuple[0].__name__])

    def run(self, source, call):
        """Run a 'cell' that defines functions, then the call, and show what it raised as IPython would."""
        filename = f"<cell {len(linecache.cache)}>"
        linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
        exec(compile(source, filename, "exec"), self.user_global_ns)
        try:
            exec(call, self.user_global_ns)
        except self.custom_exceptions as exc:
            self.CustomTB(type(exc), exc, exc.__traceback__)
        return self.shown[-1]


STUB = "def choose_action(q_values, epsilon, rng):\n    # YOUR CODE HERE\n    raise NotImplementedError()\n"


def test_a_stub_shows_one_line_naming_the_exercise():
    shell = Shell()
    assert _unfinished.register(shell)
    assert shell.run(STUB, "choose_action([0, 1], 0.1, None)") == [f"✗ {not_written_yet('choose_action')}"]


def test_a_stub_called_through_other_code_is_named_too():
    shell = Shell()
    _unfinished.register(shell)
    source = STUB + "def run_episode():\n    return [choose_action([0, 1], 0.1, None) for _ in range(3)]\n"
    assert shell.run(source, "run_episode()") == [f"✗ {not_written_yet('choose_action')}"]


def test_other_not_implemented_errors_keep_their_traceback():
    shell = Shell()
    _unfinished.register(shell)
    # From a library: the innermost frame is not in the notebook.
    assert shell.run("import gymnasium\n", "gymnasium.Env().step(0)") == ["full traceback of", "NotImplementedError"]
    # Raised by the cell itself, or on a line that is not a stub's raise.
    assert shell.run("", "raise NotImplementedError('later')") == ["full traceback of", "NotImplementedError"]
    source = "def passes_it_on():\n    error = NotImplementedError('from elsewhere')\n    raise error\n"
    assert shell.run(source, "passes_it_on()") == ["full traceback of", "NotImplementedError"]


def test_registering_twice_is_harmless():
    shell = Shell()
    assert _unfinished.register(shell)
    handler = shell.CustomTB
    assert not _unfinished.register(shell)
    assert shell.CustomTB is handler and shell.custom_exceptions == (NotImplementedError,)
    assert shell.run(STUB, "choose_action([0, 1], 0.1, None)") == [f"✗ {not_written_yet('choose_action')}"]


def test_a_handler_set_before_for_other_exceptions_keeps_working():
    shell = Shell()
    shell.set_custom_exc(
        (ZeroDivisionError,), lambda self, etype, value, tb, tb_offset=None: self.shown.append(["mine"])
    )
    assert _unfinished.register(shell)
    assert set(shell.custom_exceptions) == {ZeroDivisionError, NotImplementedError}
    assert shell.run("", "1 / 0") == ["mine"]
    assert shell.run(STUB, "choose_action([0, 1], 0.1, None)") == [f"✗ {not_written_yet('choose_action')}"]


def test_nothing_happens_outside_ipython():
    assert not _unfinished.register()


def test_in_a_kernel_the_error_output_is_one_line_and_the_cell_still_fails():
    cells = [
        "import helpers",
        STUB,
        "choose_action([0, 1], 0.1, None)",
        "import helpers  # a second import, in another cell",
        "choose_action([0, 1], 0.1, None)",
        "import gymnasium\ngymnasium.Env().step(0)",
    ]
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    NotebookClient(nb, timeout=60, kernel_name="python3", allow_errors=True).execute()
    errors = {i: out for i, c in enumerate(nb.cells) for out in c.outputs if out.output_type == "error"}
    assert sorted(errors) == [2, 4, 5]
    for i in (2, 4):
        assert errors[i].ename == "NotImplementedError"
        assert errors[i].traceback == [f"✗ {not_written_yet('choose_action')}"]
    assert len(errors[5].traceback) > 1 and "Traceback" in "".join(errors[5].traceback)


def test_in_a_kernel_run_all_still_stops_at_the_unfinished_exercise():
    cells = ["import helpers", STUB, "choose_action([0, 1], 0.1, None)", "print('not reached')"]
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    with pytest.raises(CellExecutionError):
        NotebookClient(nb, timeout=60, kernel_name="python3").execute()
    assert nb.cells[2].outputs[0].traceback == [f"✗ {not_written_yet('choose_action')}"]
    assert nb.cells[3].outputs == []
