"""Saving a trained agent and loading it back, safely (notebook 07).

An agent is stored as two files side by side:

=================  ===========================================================================
``NAME.npz``       the Q-table, a plain float64 array (loaded with ``allow_pickle=False``)
``NAME.json``      what the numbers mean: bins and cut points, action count, alpha, gamma,
                   epsilon and schedules, the training config, and the SHA-256 of the ``.npz``
=================  ===========================================================================

No pickle is involved, so loading a file cannot run code. Each file is written to a temporary
file in the same folder and then renamed over the target, so a crash mid-save never leaves a
half-written agent behind. Loading checks the kind, the format version, the checksum and the
table's shape, and says in plain words what is wrong.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from helpers._validation import check_rng
from helpers.agent import QLearningAgent
from helpers.config import QLearningConfig
from helpers.discretization import Discretizer
from helpers.schedules import ExponentialDecay, LinearDecay, Schedule, SourceDecay

__all__ = ["FORMAT_KIND", "FORMAT_VERSION", "load_agent", "load_agent_info", "save_agent"]

FORMAT_KIND = "cartpole-course/q-learning-agent"
FORMAT_VERSION = 1

_SCHEDULES: dict[str, type] = {cls.__name__: cls for cls in (SourceDecay, ExponentialDecay, LinearDecay)}

# The process's umask, read once (os.umask can only be read by setting it).
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def _paths(path: str | os.PathLike[str]) -> tuple[Path, Path]:
    """``run/agent``, ``run/agent.npz`` and ``run/agent.json`` all name the same pair."""
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"path must be a file name such as 'runs/tuned-0/agent', got {path!r}.")
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{p} is a folder; name the agent's file inside it, e.g. {p / 'agent'}.")
    if p.suffix in (".npz", ".json"):
        p = p.with_suffix("")
    return p.with_name(p.name + ".npz"), p.with_name(p.name + ".json")


def _atomic_write(target: Path, data: bytes) -> None:
    """Write ``data`` to ``target`` so that readers see the old file or the new, never half."""
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        # mkstemp creates owner-only files; give the file the permissions any new file gets.
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _schedule_to_json(schedule: Schedule | None) -> dict[str, Any] | None:
    if schedule is None:
        return None
    if type(schedule).__name__ not in _SCHEDULES:
        raise TypeError(
            f"only the helpers schedules (SourceDecay, ExponentialDecay, LinearDecay) can be saved, "
            f"got {type(schedule).__name__}."
        )
    return {"type": type(schedule).__name__, **vars(schedule)}


def _schedule_from_json(data: Any, what: str, source: Path) -> Schedule | None:
    if data is None:
        return None
    if not isinstance(data, dict) or data.get("type") not in _SCHEDULES:
        raise ValueError(f"{source} describes an unknown {what}: {data!r}.")
    params = {k: v for k, v in data.items() if k != "type"}
    try:
        return _SCHEDULES[data["type"]](**params)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source} describes an invalid {what}: {exc}") from None


def save_agent(
    agent: QLearningAgent,
    path: str | os.PathLike[str],
    *,
    config: QLearningConfig | None = None,
    metadata: dict[str, Any] | None = None,
) -> tuple[Path, Path]:
    """Save ``agent`` as ``path.npz`` (Q-table) and ``path.json`` (everything else).

    Taught in notebook 07. The folder must exist; existing files are replaced atomically.

    Args:
        agent: The agent to save; it needs a ``discretizer`` so that it can act on raw
            observations once loaded.
        path: File name without extension (``run/agent``); ``.npz`` or ``.json`` is accepted.
        config: The settings it was trained with, stored for the record.
        metadata: Any JSON-ready extras (seed, evaluation score, ...).

    Returns:
        The ``.npz`` and ``.json`` paths written.
    """
    if not isinstance(agent, QLearningAgent):
        raise TypeError(f"save_agent needs a QLearningAgent, got {type(agent).__name__}.")
    if agent.discretizer is None:
        raise ValueError("this agent has no discretizer; save_agent needs one so the loaded agent can act.")
    npz_path, json_path = _paths(path)
    if not npz_path.parent.is_dir():
        raise FileNotFoundError(f"the folder {npz_path.parent} does not exist; create it first.")
    buffer = io.BytesIO()
    np.savez(buffer, q_table=np.ascontiguousarray(agent.q_table, dtype=np.float64))
    npz_bytes = buffer.getvalue()
    description = {
        "kind": FORMAT_KIND,
        "format_version": FORMAT_VERSION,
        "q_table_file": npz_path.name,
        "q_table_sha256": hashlib.sha256(npz_bytes).hexdigest(),
        "q_table_shape": list(agent.q_table.shape),
        "state_bins": list(agent.state_bins),
        "action_size": agent.action_size,
        "cuts": [c.tolist() for c in agent.discretizer.cuts],
        "alpha": agent.alpha,
        "gamma": agent.gamma,
        "epsilon": agent.epsilon,
        "epsilon_decay": agent.epsilon_decay,
        "epsilon_min": agent.epsilon_min,
        "epsilon_schedule": _schedule_to_json(agent.epsilon_schedule),
        "learning_rate_schedule": _schedule_to_json(agent.learning_rate_schedule),
        "tie_break": agent.tie_break,
        "config": config.to_dict() if config is not None else None,
        "metadata": metadata or {},
    }
    try:
        text = json.dumps(description, indent=2, allow_nan=False) + "\n"
    except (TypeError, ValueError) as exc:
        raise ValueError(f"metadata must hold plain JSON values (numbers, strings, lists, dicts): {exc}") from None
    # The table first, then its description: a description never points at a missing table.
    _atomic_write(npz_path, npz_bytes)
    _atomic_write(json_path, text.encode())
    return npz_path, json_path


def load_agent(path: str | os.PathLike[str], *, rng: np.random.Generator | None = None) -> QLearningAgent:
    """Load an agent saved by :func:`save_agent`, checking that the files are what they claim.

    Taught in notebook 07.

    Args:
        path: The name given to :func:`save_agent` (``run/agent``, ``run/agent.npz`` or
            ``run/agent.json``).
        rng: Generator for the loaded agent's tie-breaks and exploration; default
            ``np.random.default_rng(0)``, so a loaded agent plays reproducibly.

    Raises:
        FileNotFoundError: if either file is missing.
        ValueError: if a file is not a saved agent, is of a newer format, is corrupt, or does
            not match its description (wrong shape, wrong checksum).
    """
    rng = np.random.default_rng(0) if rng is None else check_rng(rng)
    npz_path, json_path = _paths(path)
    info = _read_description(json_path)
    if not npz_path.is_file():
        raise FileNotFoundError(
            f"no saved agent at {npz_path}: save_agent writes both {npz_path.name} and {json_path.name}."
        )

    npz_bytes = npz_path.read_bytes()
    if hashlib.sha256(npz_bytes).hexdigest() != info.get("q_table_sha256"):
        raise ValueError(
            f"{npz_path} does not match {json_path} (checksum differs): the table was changed or comes from "
            "another save. Save the agent again."
        )
    if not npz_bytes.startswith(b"PK"):  # every .npz is a zip archive
        raise ValueError(f"{npz_path} is not a readable .npz file (it is not a zip archive).")
    try:
        with np.load(io.BytesIO(npz_bytes), allow_pickle=False) as data:
            if "q_table" not in data.files:
                raise ValueError(f"{npz_path} holds no 'q_table' array (it has {data.files}).")
            q_table = data["q_table"]
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise ValueError(f"{npz_path} is not a readable .npz file ({exc}).") from None
    except ValueError as exc:
        if "q_table" in str(exc):
            raise
        raise ValueError(f"{npz_path} could not be read without pickle ({exc}).") from None

    try:
        state_bins = tuple(int(n) for n in info["state_bins"])
        action_size = int(info["action_size"])
        cuts = [np.asarray(c, dtype=np.float64) for c in info["cuts"]]
        expected = (*state_bins, action_size)
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{json_path} is missing or has a malformed field: {exc}") from None
    if q_table.shape != expected:
        raise ValueError(
            f"the Q-table in {npz_path} has shape {q_table.shape}, but {json_path} describes "
            f"{expected} (bins {state_bins} and {action_size} actions)."
        )
    if q_table.dtype != np.float64 or not np.all(np.isfinite(q_table)):
        raise ValueError(f"the Q-table in {npz_path} must hold finite float64 values (dtype {q_table.dtype}).")

    try:
        discretizer = Discretizer(cuts)
        config_data = info.get("config")
        if config_data is not None:
            QLearningConfig.from_dict(config_data)  # a stored config must still be a valid one
        agent = QLearningAgent(
            state_bins,
            action_size,
            learning_rate=info["alpha"],
            gamma=info["gamma"],
            epsilon=info["epsilon"],
            epsilon_decay=info["epsilon_decay"],
            epsilon_min=info["epsilon_min"],
            rng=rng,
            discretizer=discretizer,
            epsilon_schedule=_schedule_from_json(info.get("epsilon_schedule"), "epsilon schedule", json_path),
            learning_rate_schedule=_schedule_from_json(
                info.get("learning_rate_schedule"), "learning-rate schedule", json_path
            ),
            tie_break=info.get("tie_break", "random"),
        )
    except KeyError as exc:
        raise ValueError(f"{json_path} is missing the field {exc}.") from None
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{json_path} does not describe a valid agent: {exc}") from None
    agent.q_table[...] = q_table
    return agent


def load_agent_info(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``.json`` description of a saved agent, as a dict: config, metadata, ... (notebook 07).

    Checked like :func:`load_agent` checks it (kind and format version), without the table.
    """
    _, json_path = _paths(path)
    return _read_description(json_path)


def _read_description(json_path: Path) -> dict[str, Any]:
    """Read and check the ``.json`` half of a saved agent."""
    if not json_path.is_file():
        raise FileNotFoundError(f"no saved agent at {json_path}: save_agent writes a .npz and a .json file.")
    try:
        info = json.loads(json_path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{json_path} is not valid JSON, so it is not a saved agent ({exc}).") from None
    if not isinstance(info, dict) or info.get("kind") != FORMAT_KIND:
        kind = info.get("kind") if isinstance(info, dict) else type(info).__name__
        raise ValueError(
            f"{json_path} is not a saved Q-learning agent (its kind is {kind!r}, expected {FORMAT_KIND!r})."
        )
    version = info.get("format_version")
    if version != FORMAT_VERSION:
        raise ValueError(
            f"{json_path} uses format version {version!r}; this course reads version {FORMAT_VERSION}. "
            "Save the agent again with this version of helpers."
        )
    return info
