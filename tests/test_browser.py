"""A real browser: JupyterLab on 127.0.0.1 with a token, driven by headless Chromium.

The test writes a small notebook that shows the training explorer and an animated episode,
opens it in JupyterLab, runs it, checks that the widgets and the animation are rendered (and
that no "Error displaying widget" appears), moves a slider, clicks Train, waits for the verdict
and the learning curve, and saves a screenshot in test-artifacts/.

It uses Debian's chromium (``.ci/run`` installs it when it is missing); Playwright's own browser
download is never used.
"""

import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARTIFACTS = ROOT / "test-artifacts"

pytestmark = pytest.mark.skipif(
    not Path(CHROMIUM).exists() and not os.environ.get("CI"),
    reason="needs Debian's chromium (apt-get install chromium); CI installs it",
)

CELLS = [
    "from helpers import TrainingExplorer, animate_episode, get_preset",
    "explorer = TrainingExplorer(get_preset('tuned').replace(episodes=120), seed=0)\nexplorer",
    "animate_episode('random', seed=0)",
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def lab(tmp_path):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in CELLS])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
    nbformat.write(nb, tmp_path / "explorer.ipynb")
    port, token = _free_port(), secrets.token_urlsafe(24)
    env = {
        **os.environ,
        "JUPYTER_TOKEN": token,
        "JUPYTER_RUNTIME_DIR": str(tmp_path / "rt"),
        "JUPYTER_CONFIG_DIR": str(tmp_path / "cfg"),
        "JUPYTERLAB_WORKSPACES_DIR": str(tmp_path / "ws"),
    }
    args = [
        sys.executable,
        "-m",
        "jupyter",
        "lab",
        "--no-browser",
        f"--ServerApp.port={port}",
        "--ServerApp.ip=127.0.0.1",
        "--ServerApp.port_retries=0",
        f"--ServerApp.root_dir={tmp_path}",
    ]
    if os.geteuid() == 0:
        args.append("--allow-root")
    proc = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        for _ in range(120):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}", timeout=2):
                    break
            except OSError:
                time.sleep(0.5)
        else:
            pytest.fail("JupyterLab did not start")
        yield f"http://127.0.0.1:{port}", token
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)


@pytest.mark.slow
def test_explorer_in_a_real_browser(lab):
    from playwright.sync_api import sync_playwright

    base, token = lab
    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            headless=True,
            args=[
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-sync",
                "--disable-background-networking",
                "--disable-component-update",
            ],
        )
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        try:
            page.goto(f"{base}/lab/tree/explorer.ipynb?token={token}", timeout=120_000)
            page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=120_000)
            train = page.get_by_role("button", name="Train")
            # Run All, once the kernel is idle; a run requested while the kernel is still
            # connecting can be dropped, so ask again if nothing appears.
            for _attempt in range(6):
                try:
                    accept = page.locator(".jp-Dialog .jp-mod-accept")
                    if accept.count():  # "Select Kernel" can come up while the session starts
                        accept.first.click(timeout=10_000)
                    page.wait_for_selector("[data-status='idle']", timeout=60_000)
                    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click(timeout=10_000)
                    page.get_by_text("Run All Cells", exact=True).click(timeout=10_000)
                    train.wait_for(timeout=15_000)
                    break
                except Exception:
                    continue
            train.wait_for(timeout=30_000)
            gif = page.locator("img[src^='data:image/gif']")
            gif.wait_for(timeout=120_000)
            assert "Error displaying widget" not in page.content()
            assert gif.evaluate("img => img.naturalWidth") == 300

            # Move the first slider (alpha, at its maximum) one step down and check its readout.
            readout = page.locator(".widget-readout").first
            before = readout.inner_text()
            page.locator(".widget-slider .noUi-handle").first.focus()
            page.keyboard.press("ArrowLeft")
            page.wait_for_function(
                "before => document.querySelector('.widget-readout').innerText !== before", arg=before, timeout=10_000
            )

            train.click()
            page.wait_for_function(
                "() => [...document.querySelectorAll('.widget-html')].some(e => e.innerText.includes('Greedy mean'))",
                timeout=180_000,
            )
            curve = page.locator("img.widget-image").first
            curve.wait_for(timeout=30_000)
            assert curve.evaluate("img => img.naturalWidth") > 100  # the learning curve was drawn
            text = page.locator(".widget-html").filter(has_text="Greedy mean").inner_text()
            assert re.search(r"Trained 120 episodes", text), text
            alpha = page.evaluate("() => document.querySelector('.widget-readout').innerText")
            assert alpha == "0.99", alpha  # the run used the moved slider's value
            assert "Error displaying widget" not in page.content()
            page.screenshot(path=str(ARTIFACTS / "explorer.png"), full_page=True)
        except Exception:
            page.screenshot(path=str(ARTIFACTS / "explorer-failure.png"), full_page=True)
            raise
        finally:
            browser.close()
    assert (ARTIFACTS / "explorer.png").stat().st_size > 10_000
