"""The paper's reported values and the thresholds by which a claim is judged, read from ``paper.toml``."""
from __future__ import annotations

from orchestrator.app import toml_io
from importlib import resources

__all__ = ["PAPER", "JUDGE"]

_DATA = toml_io.loads(resources.files("orchestrator.campaigns.reproduction").joinpath("paper.toml").read_text())
PAPER: dict = _DATA["paper"]
JUDGE: dict = {k: tuple(v) if isinstance(v, list) else v for k, v in _DATA["judge"].items()}
