"""The pinned environment, Binder's copy of it, and the two set-up commands."""

import importlib.metadata
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def pins(path: Path) -> dict[str, str]:
    out = {}
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        match = re.fullmatch(r"([A-Za-z0-9_.-]+)(\[[a-z0-9,-]+\])?==([0-9][0-9A-Za-z.]*)", line)
        assert match, f"{path.name}: {line!r} is not an exact pin (name==version)"
        out[match.group(1).lower().replace("_", "-")] = match.group(3)
    return out


def test_binder_pins_the_same_versions():
    assert pins(ROOT / "binder" / "requirements.txt") == pins(ROOT / "requirements.txt")


def test_the_course_packages_are_pinned():
    required = {"gymnasium", "numpy", "scipy", "numba", "matplotlib", "jupyterlab", "ipywidgets", "ipykernel"}
    required |= {"nbval", "pytest", "tqdm"}
    assert required <= set(pins(ROOT / "requirements.txt"))
    assert "gymnasium[classic-control]==" in (ROOT / "requirements.txt").read_text()


def test_installed_versions_are_the_pinned_ones():
    wrong = {}
    for name, version in pins(ROOT / "requirements.txt").items():
        installed = importlib.metadata.version(name)
        if installed != version:
            wrong[name] = (version, installed)
    assert not wrong, f"pinned vs installed: {wrong}; run `make test` (it builds .venv from requirements.txt)"


def test_binder_names_the_python_version():
    runtime = (ROOT / "binder" / "runtime.txt").read_text().strip()
    assert re.fullmatch(r"python-3\.\d+", runtime)
    assert f'requires-python = ">={runtime.removeprefix("python-")}"' in (ROOT / "pyproject.toml").read_text()
    if os.environ.get("CI"):
        assert runtime == f"python-{sys.version_info.major}.{sys.version_info.minor}", "CI runs another Python"


def test_binder_installs_the_helpers_package():
    post_build = (ROOT / "binder" / "postBuild").read_text()
    assert "pip install" in post_build and "-e ." in post_build
    assert os.access(ROOT / "binder" / "postBuild", os.X_OK)


def test_ci_runs_the_readme_test_command():
    assert "make test" in (ROOT / ".ci" / "run").read_text()
    readme = (ROOT / "README.md").read_text()
    assert "make lab" in readme and "make test" in readme
    assert "pip install -r requirements.txt" in readme and "pip install -e ." in readme


def test_readme_binder_badge_opens_the_first_notebook():
    readme = (ROOT / "README.md").read_text()
    first = re.search(r"^FIRST_NOTEBOOK := (\S+)$", (ROOT / "Makefile").read_text(), re.M).group(1)
    assert f"urlpath=lab/tree/{first}" in readme
    assert (ROOT / first).is_file()


def test_lab_command_never_disables_authentication():
    makefile = (ROOT / "Makefile").read_text()
    assert "--ServerApp.ip=127.0.0.1" in makefile
    assert "0.0.0.0" not in makefile and "token=''" not in makefile and 'token=""' not in makefile
    assert 'JUPYTER_TOKEN=$$($(BIN)/python -c "import secrets' in makefile  # a fresh random token
    assert "--ServerApp.port_retries=0" in makefile  # never silently serve on another port


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening_addresses(port: int) -> set[str]:
    """Local addresses with a listening TCP socket on ``port``, read from /proc/net/tcp{,6}."""
    found = set()
    for name in ("tcp", "tcp6"):
        table = Path("/proc/net") / name
        if not table.exists():
            continue
        for line in table.read_text().splitlines()[1:]:
            fields = line.split()
            address, hex_port = fields[1].rsplit(":", 1)
            if int(hex_port, 16) == port and fields[3] == "0A":  # 0A = LISTEN
                found.add(address)
    return found


@pytest.mark.skipif(sys.platform != "linux", reason="reads /proc/net/tcp")
def test_make_lab_serves_on_loopback_with_a_token(tmp_path):
    port = _free_port()
    stamp = tmp_path / "installed"
    stamp.touch()  # the environment running this test is the installed one
    bin_dir = Path(sys.executable).parent
    env = {**os.environ, "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime"), "JUPYTER_CONFIG_DIR": str(tmp_path / "cfg")}
    proc = subprocess.Popen(
        ["make", "-s", "lab", f"BIN={bin_dir}", f"STAMP={stamp}", f"LAB_PORT={port}", "LAB_ARGS=--no-browser"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
        start_new_session=True,
    )
    try:
        first_line = proc.stdout.readline()
        match = re.search(r"http://127\.0\.0\.1:(\d+)/lab\?token=(\S+)", first_line)
        assert match, first_line
        assert int(match.group(1)) == port and len(match.group(2)) >= 32
        token = match.group(2)
        status = None
        for _ in range(120):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}", timeout=2) as r:
                    status = r.status
                break
            except (urllib.error.URLError, ConnectionError):
                time.sleep(0.5)
        assert status == 200, "JupyterLab did not start"
        with pytest.raises(urllib.error.HTTPError) as denied:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/api/contents", timeout=5)
        assert denied.value.code == 403  # no token, no access
        denied.value.close()
        # Listening on loopback only: 127.0.0.1 is 0100007F in /proc/net/tcp.
        assert _listening_addresses(port) == {"0100007F"}
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.stdout.close()


def test_readme_has_no_unfilled_placeholders():
    readme = (ROOT / "README.md").read_text()
    assert not re.findall(r"\b[A-Z]+_TABLE\b", readme)
    assert "TODO" not in readme and "TBD" not in readme
