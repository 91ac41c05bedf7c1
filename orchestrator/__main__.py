"""``python -m orchestrator``: the same command line as ``tlp-cosim``."""
from orchestrator.cli import entry

entry()
