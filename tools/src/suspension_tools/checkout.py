"""Where the repository checkout is whose FMUs (dist/) and Rust tools (target/) the tools use.

The package is installed editable from ``<checkout>/tools`` (scripts/setup-venv.sh), so the
checkout is the ancestor of this file that holds ``Cargo.toml`` and ``tools/pyproject.toml``.
``SUSPENSION_CHECKOUT`` overrides it (e.g. for a non-editable install); without either, the
current directory."""
from __future__ import annotations

import os
import pathlib


def _find() -> pathlib.Path:
    env = os.environ.get("SUSPENSION_CHECKOUT")
    if env:
        return pathlib.Path(env).resolve()
    for p in pathlib.Path(__file__).resolve().parents:
        if (p / "Cargo.toml").is_file() and (p / "tools" / "pyproject.toml").is_file():
            return p
    return pathlib.Path.cwd()


#: The repository root.
ROOT = _find()
