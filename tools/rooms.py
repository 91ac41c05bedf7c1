"""The rooms of the code base, their imports and the rules they keep (docs/architecture.md).

    python tools/rooms.py            # print the room diagram (Mermaid) and any broken rule
    python tools/rooms.py --write    # write the diagram into docs/architecture.md

Every ``import`` of every module is read from the source (``ast``: imports
inside functions count too) and mapped to the room of the module it names.
``tests/test_architecture.py`` holds the rules and checks that the diagram in
docs/architecture.md is the one this script draws.
"""
from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "architecture.md"
BEGIN, END = "<!-- rooms:begin (tools/rooms.py --write) -->", "<!-- rooms:end -->"

# room: what it holds (most specific prefix first)
ROOMS = {
    "fmus.contract": "the joint contract and the unit table: names and units, no physics",
    "fmus.adapters": "the FMU adapters (pythonfmu)",
    "fmus.physics": "the physics: hull, tendon, waves, shared kernels",
    "orchestrator.engine": "FMI, system description, coupling schemes, run loop, observers",
    "orchestrator.reference": "the monolithic reference and the modes",
    "orchestrator.analysis": "time-series statistics and spectra",
    "orchestrator.app": "scenarios, presets, build, runner, run.json",
    "orchestrator.campaigns": "studies, the paper's reproduction, ensembles, figures",
    "orchestrator.export": "SSP for other FMI tools",
    "orchestrator.cli": "the command line: one sub-command per job",
}
ADAPTERS = ("fmus.common.fmi_adapter", "fmus.tendon.tendon_fmu_base")
CONTRACT = ("fmus.common.hinge", "fmus.common.units")
EXTERNAL = {"pythonfmu": "pythonfmu", "fmpy": "fmpy"}

# (room, rooms it must never import, why)
RULES = (
    ("fmus.physics", {"fmus.adapters", "pythonfmu", "fmpy", "orchestrator.engine", "orchestrator.reference",
                      "orchestrator.analysis", "orchestrator.app", "orchestrator.campaigns", "orchestrator.export"},
     "physics knows nothing of FMI or of the orchestrator"),
    ("fmus.contract", {"fmus.adapters", "fmus.physics", "pythonfmu", "fmpy"},
     "the contract is names and units, readable by both sides"),
    ("orchestrator.engine", {"fmus.physics", "fmus.adapters", "pythonfmu", "orchestrator.reference",
                             "orchestrator.analysis", "orchestrator.app", "orchestrator.campaigns",
                             "orchestrator.export"},
     "the engine knows the FMUs only through FMI (and the contract's names)"),
    ("orchestrator.analysis", {"orchestrator.engine", "orchestrator.reference", "orchestrator.app",
                               "orchestrator.campaigns", "orchestrator.export", "fmpy", "pythonfmu",
                               "fmus.adapters"},
     "statistics of time series need no simulator"),
    ("orchestrator.export", {"pythonfmu", "fmus.adapters", "fmus.physics", "orchestrator.campaigns",
                             "orchestrator.app"},
     "an exporter writes files from FMUs it reads through FMI"),
    ("orchestrator.reference", {"fmus.adapters", "pythonfmu", "fmpy", "orchestrator.app", "orchestrator.campaigns",
                                "orchestrator.export"},
     "the reference runs the physics without FMI"),
)


def room_of(module: str) -> str | None:
    """The room of a module name, or the external package's name, or None (the standard library...)."""
    top = module.split(".")[0]
    if top in EXTERNAL:
        return EXTERNAL[top]
    if module in CONTRACT:
        return "fmus.contract"
    if top == "fmus":
        name = module.rsplit(".", 1)[-1]
        if module in ADAPTERS or name.startswith("tlp_") and name.endswith("_fmu"):
            return "fmus.adapters"
        return "fmus.physics"
    if module == "orchestrator.__main__":
        return "orchestrator.cli"
    if top == "orchestrator":
        parts = module.split(".")
        return ".".join(parts[:2]) if len(parts) > 1 and f"orchestrator.{parts[1]}" in ROOMS else "orchestrator"
    return None


def modules() -> dict[str, Path]:
    out = {}
    for pkg in ("fmus", "orchestrator"):
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            name = ".".join(rel.parts)
            out[name[:-len(".__init__")] if name.endswith(".__init__") else name] = path
    return out


def imports(path: Path, module: str) -> set[str]:
    """The modules ``path`` imports (absolute names; relative imports resolved against ``module``)."""
    tree = ast.parse(path.read_text(), str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = module.split(".")[: -node.level] if not path.name == "__init__.py" else \
                    module.split(".")[: len(module.split(".")) - node.level + 1]
                base = ".".join(pkg + ([base] if base else []))
            out.add(base)
            # "from orchestrator.app import build" names the module orchestrator.app.build
            out.update(f"{base}.{a.name}" for a in node.names)
    return out


def edges() -> dict[tuple[str, str], list[str]]:
    """{(room, imported room): [the modules that import it]}."""
    out: dict[tuple[str, str], list[str]] = {}
    mods = modules()
    for name, path in mods.items():
        src = room_of(name)
        for imp in imports(path, name):
            dst = room_of(imp)
            if dst is None or dst == src or dst == "orchestrator" or src == "orchestrator":
                continue
            # "from package import name" adds package.name: only real modules or packages count
            if imp.split(".")[0] in ("fmus", "orchestrator") and imp not in mods and \
                    not any(m.startswith(imp + ".") for m in mods):
                continue
            out.setdefault((src, dst), []).append(name)
    return out


def body_crossings() -> list[str]:
    """Physics modules of one body (fmus.hull, fmus.tendon, fmus.waves) that import another body's:
    what the bodies share lives in fmus.common."""
    found = []
    for name, path in modules().items():
        parts = name.split(".")
        if len(parts) < 2 or parts[1] not in ("hull", "tendon", "waves") or room_of(name) != "fmus.physics":
            continue
        for imp in imports(path, name):
            other = imp.split(".")
            if len(other) > 1 and other[0] == "fmus" and other[1] in ("hull", "tendon", "waves") \
                    and other[1] != parts[1] and not (parts[1] in ("hull", "tendon") and other[1] == "waves"):
                found.append(f"{name} imports {imp}: bodies share only fmus.common (and the sea)")
    return found


def violations() -> list[str]:
    found = body_crossings()
    e = edges()
    for room, forbidden, why in RULES:
        for (src, dst), who in sorted(e.items()):
            if src == room and dst in forbidden:
                found.append(f"{room} imports {dst} ({', '.join(sorted(set(who)))}): {why}")
    return found


def mermaid() -> str:
    ids = {r: r.replace(".", "_") for r in list(ROOMS) + list(EXTERNAL.values())}
    lines = ["```mermaid", "flowchart TD"]
    for r, what in ROOMS.items():
        lines.append(f'    {ids[r]}["{r}<br/><small>{what}</small>"]')
    for r in EXTERNAL.values():
        lines.append(f"    {ids[r]}([{r}])")
    for (src, dst) in sorted(edges()):
        lines.append(f"    {ids[src]} --> {ids[dst]}")
    lines.append("```")
    return "\n".join(lines)


def block() -> str:
    return f"{BEGIN}\n{mermaid()}\n{END}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="the rooms of the code base and their import rules")
    ap.add_argument("--write", action="store_true", help="write the diagram into docs/architecture.md")
    a = ap.parse_args(argv)
    if a.write:
        text = DOC.read_text()
        i, j = text.index(BEGIN), text.index(END) + len(END)
        DOC.write_text(text[:i] + block() + text[j:])
        print(f"wrote the diagram into {DOC.relative_to(ROOT)}")
    else:
        print(mermaid())
    bad = violations()
    for v in bad:
        print("rule broken:", v, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
