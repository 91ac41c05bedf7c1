"""Every shell command of README.md and of docs/*.md (their ```bash blocks) runs and exits 0, as a
newcomer would type it at the top of the
checkout (here a fresh folder holding a copy of its examples/, so that nothing is written into the
checkout), with a fresh tlp-cosim cache (the FMUs built and the kernels compiled on first use): only the simulated
durations are cut, and a Dask scheduler is started where the README names one. A command that cannot
run here is listed in SKIPPED with the reason, and a listed command that the docs no longer hold
fails the test, so neither list goes stale."""
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("documented-commands")]

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
# README first: it builds the FMUs (tlp-cosim build) that the docs' fmpy examples load from build/fmus/
SOURCES = [README] + sorted((ROOT / "docs").glob("*.md"))
SKIPPED = {
    "python3 -m venv .venv && . .venv/bin/activate && pip install -e '.[test]'":
        ".ci/run makes exactly this environment on a clean clone before it runs the suite",
    "python -m pytest": "the suite itself",
    "tlp-cosim reproduce": "9 minutes; its quick form below runs the same study, as tests/test_reproduce.py does",
    "tlp-cosim reproduce --quick": "tests/test_reproduce.py runs this command (with --out and --fmu-dir) and "
                                   "checks its report",
    "dask scheduler": "a server that runs until stopped: the test starts its scheduler as distributed does",
    "dask worker tcp://HEAD:8786 --nworkers 8 --nthreads 1": "a server on a compute node: the test's cluster "
                                                             "starts its worker",
}
# programs a doc runs "if installed" (not Python packages of the project)
OPTIONAL = {"cosim": "libcosim's command line"}
# the simulated time of a run or of each realisation [s]: the command, not the physics, is under test
# (an ensemble needs some record past its start-up for its statistics)
DURATION = {"run": "4", "ensemble": "60"}


def readme_commands(text: str) -> list[str]:
    """The commands of the ```bash blocks, continuation lines joined, comments dropped."""
    out = []
    for block in re.findall(r"```bash\n(.*?)```", text, re.S):
        for line in block.replace("\\\n", " ").splitlines():
            cmd = re.split(r"\s+#", " " + line, maxsplit=1)[0].strip()
            if cmd:
                out.append(re.sub(r"\s+", " ", cmd))
    return out


def shortened(argv: list[str], scheduler: str) -> list[str]:
    """``argv`` with a short simulated time, one seed per Hs and the test's scheduler."""
    argv = list(argv)
    sub = argv[1] if len(argv) > 1 else ""
    if sub in DURATION and "--help" not in argv:
        if "--duration" in argv:
            argv[argv.index("--duration") + 1] = DURATION[sub]
        else:
            argv += ["--duration", DURATION[sub]]
    if "--seeds" in argv:
        i = argv.index("--seeds") + 1
        argv[i] = re.split(r"[-,]", argv[i])[0]
    if "--scheduler" in argv:
        argv[argv.index("--scheduler") + 1] = scheduler
    # an absolute output folder of the README's (a shared disk) goes into the test's folder
    return [a.lstrip("/") if a.startswith("/shared/") else a for a in argv]


def _executable(name: str) -> list[str]:
    """The console script installed beside this Python (the README's ``tlp-cosim``, ``fmpy``)."""
    script = Path(sys.executable).parent / name
    if script.exists():
        return [str(script)]
    return [sys.executable, "-m", {"tlp-cosim": "orchestrator", "fmpy": "fmpy"}[name]]


def all_commands() -> list[tuple[str, str]]:
    """(file, command) of every source, README first."""
    return [(p.relative_to(ROOT).as_posix(), c) for p in SOURCES for c in readme_commands(p.read_text())]


def test_the_docs_list_their_commands_and_the_skipped_ones_are_still_there():
    cmds = all_commands()
    assert len([c for f, c in cmds if f == "README.md"]) >= 25 and len({f for f, _ in cmds}) >= 3
    programs = {"python3", "python", "tlp-cosim", "fmpy", "dask", *OPTIONAL}
    assert all(c.split()[0] in programs for _, c in cmds), [c for _, c in cmds if c.split()[0] not in programs]
    missing = set(SKIPPED) - {c for _, c in cmds}
    assert not missing, f"SKIPPED lists commands the docs no longer have: {missing}"


def test_every_documented_command_runs_and_exits_0(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    cache = tmp_path / "cache"
    work = tmp_path / "work"
    monkeypatch.setenv("TLP_COSIM_CACHE_DIR", str(cache))
    shutil.copytree(ROOT / "examples", work / "examples")
    # "a TOML file of your own ...: copy [examples/scenario_all_keys.toml] and change what you need"
    shutil.copy(ROOT / "examples" / "scenario_all_keys.toml", work / "my_scenario.toml")
    env = {**os.environ, "TLP_COSIM_CACHE_DIR": str(cache), "MPLBACKEND": "Agg"}
    ran, failed = [], []
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        for source, cmd in all_commands():
            if cmd in SKIPPED or (cmd.split()[0] in OPTIONAL and not shutil.which(cmd.split()[0])):
                continue
            argv = shortened(shlex.split(cmd), cluster.scheduler_address)
            exe = [shutil.which(argv[0])] if argv[0] in OPTIONAL else _executable(argv[0])
            proc = subprocess.run(exe + argv[1:], cwd=work, env=env, capture_output=True, text=True, timeout=900)
            ran.append(cmd)
            if proc.returncode != 0:
                failed.append(f"{source}: {cmd}\n  ran as: {shlex.join(argv)}\n  exit {proc.returncode}: "
                              f"{(proc.stderr or proc.stdout).strip()[-600:]}")
    assert not failed, "\n".join(failed)
    assert len(ran) >= 30
    # what the commands promise is there: the main job's folder, the fmpy run's file, the export
    assert list((work / "results").glob("case1_beam_all_hs9_seed1-*/results.nc"))
    for name in ("tendon.csv", "spring.csv", "hull.csv", "waves.csv"):
        assert (work / name).stat().st_size > 1000, name
    assert (work / "case1.ssp").exists() and (work / "case1-osp" / "OspSystemStructure.xml").exists()
