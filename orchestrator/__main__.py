"""``python -m orchestrator``: the same command line as ``tlp-cosim``."""
from orchestrator.app.cli import entry

entry()
