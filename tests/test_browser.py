"""A real browser: JupyterLab on 127.0.0.1 with a token, driven by headless Chromium.

The test opens the course's own notebooks, not a notebook written for the test:

* ``04_training.ipynb`` holds the training explorer (its "Try it" section). The test runs the
  whole notebook (Run All), checks that the explorer is rendered and that no cell failed and no
  "Error displaying widget" appeared, moves a slider, clicks Train, watches the learning curve
  change while it trains, waits for the verdict, and saves the explorer as
  ``test-artifacts/explorer.png``.
* ``05_evaluation.ipynb`` holds the animated episode and the episode player. The test runs it,
  checks that the GIF is shown at its size, steps the player forward one frame and then to the
  end, and saves the player as ``test-artifacts/episode.png``.

Each notebook is copied byte for byte into the server's temporary root and opened from there,
so that the outputs JupyterLab saves never land in the repository's notebooks.

It uses Debian's chromium (``.ci/run`` installs it when it is missing); Playwright's own browser
download is never used.
"""

import json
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

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARTIFACTS = ROOT / "test-artifacts"
EXPLORER_NOTEBOOK = "04_training.ipynb"  # TrainingExplorer, in its "Try it" section
EPISODE_NOTEBOOK = "05_evaluation.ipynb"  # animate_episode and EpisodePlayer

pytestmark = pytest.mark.skipif(
    not Path(CHROMIUM).exists() and not os.environ.get("CI"),
    reason="needs Debian's chromium (apt-get install chromium); CI installs it",
)

# Any cell that failed or wrote to stderr (JupyterLab renders both with this mime type).
FAILED_CELL = ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def lab(tmp_path):
    root = tmp_path / "root"
    root.mkdir()
    for name in (EXPLORER_NOTEBOOK, EPISODE_NOTEBOOK):
        shutil.copyfile(ROOT / "notebooks" / name, root / name)
    # Attach every cell to the page ("none"), not only those near the viewport, so that the
    # outputs of the last cells are there to be checked without scrolling.
    settings = tmp_path / "settings" / "@jupyterlab" / "notebook-extension"
    settings.mkdir(parents=True)
    (settings / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "none"}))
    port, token = _free_port(), secrets.token_urlsafe(24)
    env = {
        **os.environ,
        "JUPYTER_TOKEN": token,
        "JUPYTER_RUNTIME_DIR": str(tmp_path / "rt"),
        "JUPYTER_CONFIG_DIR": str(tmp_path / "cfg"),
        "JUPYTERLAB_WORKSPACES_DIR": str(tmp_path / "ws"),
        "JUPYTERLAB_SETTINGS_DIR": str(tmp_path / "settings"),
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
        f"--ServerApp.root_dir={root}",
        "--LabApp.expose_app_in_browser=True",  # window.jupyterapp, to run the Run All command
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


# JupyterLab's own command behind Run > Run All Cells. It is run through the app object
# (exposed with --LabApp.expose_app_in_browser) rather than by clicking through the menu, and only
# once the kernel is connected and idle: a run requested earlier can be dropped, and asking again
# would clear the first run's outputs.
KERNEL_READY = """() => {
    const panel = window.jupyterapp?.shell.currentWidget;
    const kernel = panel?.sessionContext?.session?.kernel;
    return Boolean(panel?.content?.widgets?.length && kernel?.connectionStatus === 'connected'
                   && kernel.status === 'idle');
}"""
RUN_ALL = """() => {
    window.runAll = 'running';
    window.jupyterapp.commands.execute('notebook:run-all-cells').then(ok => { window.runAll = ok ? 'ok' : 'failed'; },
                                                                        error => { window.runAll = String(error); });
}"""


def _open_and_run_all(page, base, token, notebook, ready, *, timeout_s=120):
    """Open ``notebook`` in a workspace of its own, run all its cells, and wait until ``ready`` shows.

    A failed cell ends the wait at once, with its message.
    """
    workspace = notebook.split("_")[0]
    page.goto(f"{base}/lab/workspaces/nb{workspace}/tree/{notebook}?token={token}", timeout=120_000)
    deadline = time.monotonic() + timeout_s
    while not page.evaluate(KERNEL_READY):
        accept = page.locator(".jp-Dialog .jp-mod-accept")
        if accept.count():  # "Select Kernel" can come up while the session starts
            accept.first.click(timeout=10_000)
        if time.monotonic() > deadline:
            pytest.fail(f"{notebook}: the kernel did not become ready within {timeout_s} s")
        page.wait_for_timeout(250)
    page.evaluate(RUN_ALL)
    while (state := page.evaluate("() => window.runAll")) == "running":
        if time.monotonic() > deadline:
            pytest.fail(f"{notebook}: Run All did not finish within {timeout_s} s")
        page.wait_for_timeout(250)
    failed = page.locator(FAILED_CELL)
    if state != "ok" or failed.count():
        message = failed.first.inner_text()[:2000] if failed.count() else state
        pytest.fail(f"{notebook}: Run All failed in the browser:\n{message}")
    ready.first.wait_for(timeout=30_000)


@pytest.mark.slow
def test_course_notebooks_in_a_real_browser(lab):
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
            # ---- notebook 04: the training explorer
            outputs = page.locator(".jp-Notebook .jp-OutputArea-output")
            # Matched by its text: the icon's glyph is part of the button's accessible name.
            train_button = page.locator("button.widget-button", has_text=re.compile(r"^Train$"))
            train = outputs.locator(train_button)
            _open_and_run_all(page, base, token, EXPLORER_NOTEBOOK, train)
            explorer = outputs.filter(has=train_button)
            assert explorer.count() == 1
            assert "Error displaying widget" not in page.content()
            episodes = explorer.locator(".widget-slider").filter(has_text="episodes").locator(".widget-readout")
            assert int(episodes.inner_text()) >= 10

            # Move the first slider (alpha) one step down with the keyboard and check its readout.
            readout = explorer.locator(".widget-readout").first
            before = readout.inner_text()
            explorer.locator(".widget-slider .noUi-handle").first.focus()
            page.keyboard.press("ArrowLeft")
            expected = f"{float(before) - 0.01:.2f}"
            page.wait_for_function(
                "([el, want]) => el.innerText === want", arg=[readout.element_handle(), expected], timeout=10_000
            )

            # Record every image the curve shows while it trains, then train.
            curve = explorer.locator("img.widget-image")
            curve.evaluate(
                "img => { window.curveImages = []; new MutationObserver(() => window.curveImages.push(img.src))"
                ".observe(img, {attributes: true, attributeFilter: ['src']}); }"
            )
            train.click()
            status = explorer.locator(".widget-html").filter(has_text="Greedy mean")
            status.wait_for(timeout=120_000)
            text = status.inner_text()
            assert re.search(rf"Trained {episodes.inner_text()} episodes", text), text
            assert curve.is_visible() and curve.evaluate("img => img.naturalWidth") > 100  # the learning curve
            shown = page.evaluate("window.curveImages")
            assert len(set(shown)) >= 2, f"the curve should change while training, got {len(shown)} image(s)"
            assert readout.inner_text() == expected  # the slider kept the moved value through the run
            assert "Error displaying widget" not in page.content()
            explorer.screenshot(path=str(ARTIFACTS / "explorer.png"))  # the controls, the curve and the verdict

            # ---- notebook 05: the animated episode and the episode player
            player_step = outputs.filter(has=page.locator(".widget-play"))
            _open_and_run_all(page, base, token, EPISODE_NOTEBOOK, player_step)
            gif = page.locator("img[src^='data:image/gif']")
            gif.wait_for(timeout=30_000)
            assert gif.evaluate("img => img.naturalWidth") == 300  # 600-pixel frames, halved
            frame = player_step.locator("img.widget-image")
            info = player_step.locator(".widget-html")
            assert re.search(r"step 0 of \d+", info.inner_text()), info.inner_text()
            first_frame = frame.get_attribute("src")
            player_step.locator(".widget-slider .noUi-handle").first.focus()
            page.keyboard.press("ArrowRight")  # one step on
            page.wait_for_function("el => /step 1 of/.test(el.innerText)", arg=info.element_handle(), timeout=10_000)
            page.keyboard.press("End")  # to the last frame, which looks different from the first
            page.wait_for_function("el => /time limit/.test(el.innerText)", arg=info.element_handle(), timeout=10_000)
            page.wait_for_function(
                "([el, src]) => el.src !== src", arg=[frame.element_handle(), first_frame], timeout=10_000
            )
            assert "Error displaying widget" not in page.content()
            player_step.screenshot(path=str(ARTIFACTS / "episode.png"))
        except BaseException:  # pytest.fail raises a BaseException
            page.screenshot(path=str(ARTIFACTS / "browser-failure.png"), full_page=True)
            raise
        finally:
            browser.close()
    assert (ARTIFACTS / "explorer.png").stat().st_size > 10_000
    assert (ARTIFACTS / "episode.png").stat().st_size > 10_000
