"""Where the pipeline reads and writes: one configuration object (docs/design.md §6).

Every folder the pipeline uses comes from `paths()`; nothing else computes them.

- ``root``: the project -- the checkout that holds ``scenes/`` and ``tests/reference/``.  When this
  package runs from a checkout, that checkout; when it is installed (site-packages), the current
  directory, so an installed package never writes into site-packages.
- ``figures``: the outputs, ``<root>/figures`` (``PIPELINE_FIGURES_DIR`` overrides).
- ``cache``: small derived state (variant probe, registry index), ``<root>/.cache``
  (``PIPELINE_CACHE_DIR`` overrides).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Paths:
    """The folders of one project.  See the module docstring for what each holds."""

    root: Path
    figures: Path
    cache: Path

    @property
    def scenes(self) -> Path:
        """Scene modules (``partN/*.py``) and the slide text (``partN.md``)."""
        return self.root / "scenes"

    @property
    def references(self) -> Path:
        """The committed ci-preset reference images."""
        return self.root / "tests" / "reference"


def project_root() -> Path:
    """The checkout this package lives in, or the current directory for an installed package."""
    checkout = PACKAGE.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / "scenes").is_dir():
        return checkout
    return Path.cwd()


def paths() -> Paths:
    """The project's folders, with the environment overrides applied (read on every call)."""
    root = project_root()
    figures = os.environ.get("PIPELINE_FIGURES_DIR")
    cache = os.environ.get("PIPELINE_CACHE_DIR")
    return Paths(
        root=root,
        figures=Path(figures).resolve() if figures else root / "figures",
        cache=Path(cache).resolve() if cache else root / ".cache",
    )
