"""The import rules of docs/architecture.md, read from the sources, and the room diagram kept current.

``tools/rooms.py`` maps every import of every module (inside functions too) to its room; a broken
rule names the importing modules and the reason for the rule.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("rooms", ROOT / "tools" / "rooms.py")
rooms = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rooms)


def test_every_import_rule_holds():
    assert rooms.violations() == []


def test_the_rules_see_imports_inside_functions(tmp_path):
    # the engine importing physics inside a function still breaks its rule
    f = tmp_path / "probe.py"
    f.write_text("def f():\n    from fmus.hull.equilibrium import stable_equilibrium\n")
    assert "fmus.hull.equilibrium" in rooms.imports(f, "orchestrator.engine.probe")
    assert rooms.room_of("fmus.hull.equilibrium") == "fmus.physics"
    assert rooms.room_of("fmus.hull.tlp_hull_fmu") == "fmus.adapters"
    assert rooms.room_of("fmus.common.hinge") == "fmus.contract"
    assert rooms.room_of("orchestrator.engine.coupling.ijcsa") == "orchestrator.engine"


def test_every_module_is_in_a_room():
    loose = [m for m in rooms.modules() if rooms.room_of(m) in (None, "orchestrator")
             and m not in ("orchestrator", "fmus")]
    assert loose == []


def test_the_diagram_in_the_documentation_is_current():
    text = (ROOT / "docs" / "architecture.md").read_text()
    assert rooms.block() in text, "docs/architecture.md is out of date: run 'python tools/rooms.py --write'"
