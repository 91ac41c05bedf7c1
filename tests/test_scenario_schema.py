"""The scenario schema: every key typed and bounded before anything is loaded (orchestrator/app/schema.py).

A property-based test (hypothesis) throws scenarios of random keys, types and values at the loader:
NaN, infinities, huge numbers, wrong types, unicode. Each must end one of two ways: a one-line error
that names a key (or the file), or a scenario whose every value is of its declared type and inside
its declared range. A second property runs a few generated scenarios through the command line: each
completes or stops inside the model's range with its own rows (exit 0 or 1), else is refused in one
line (exit 2).
"""
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from orchestrator.app import schema
from orchestrator.app.scenario import DEFAULTS, ScenarioError, load_scenario, scenario_from_data, step_warnings
from orchestrator.cli import main

SECTIONS = list(schema.SECTIONS)
KEYS = [(s, p.name) for s, ps in schema.SECTIONS.items() for p in ps]

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.floats(min_value=-1e3, max_value=1e3),
    st.integers(min_value=-2**70, max_value=2**70), st.integers(min_value=-5, max_value=100),
    st.booleans(), st.text(max_size=40), st.sampled_from(["false", "no", "true", "1", "beam", "jonswap", "uniform"]),
    st.lists(st.integers(), max_size=3), st.none(),
)


@st.composite
def raw_scenarios(draw):
    raw = {}
    for _ in range(draw(st.integers(1, 4))):
        if draw(st.integers(0, 9)) == 0:    # now and then a key that does not exist
            section, key = draw(st.sampled_from(SECTIONS + ["hulll"])), draw(st.text(min_size=1, max_size=12))
        else:
            section, key = draw(st.sampled_from(KEYS))
        raw.setdefault(section, {})[key] = draw(values)
    return raw


def _is_valid(p, v) -> bool:
    if p.kind is bool:
        return type(v) is bool
    if p.kind is str:
        return isinstance(v, str)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        return False
    if p.kind is int and not isinstance(v, int):
        return False
    lo = p.lo if isinstance(p.lo, (int, float)) else -math.inf
    hi = p.hi if isinstance(p.hi, (int, float)) else math.inf
    return (v > lo if p.lo_open else v >= lo) and (v < hi if p.hi_open else v <= hi)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(raw_scenarios())
def test_any_scenario_is_refused_in_one_line_naming_the_key_or_fully_valid(raw):
    try:
        sc = scenario_from_data({s: {k: v for k, v in d.items() if v is not None} for s, d in raw.items()}, "t.toml")
    except ScenarioError as exc:
        msg = str(exc)
        assert "\n" not in msg and msg.startswith("t.toml: ")
        named = [f"{s}.{schema.key_text(k)}" for s, d in raw.items() for k in d] + \
            [f"[{schema.key_text(s)}]" for s in raw]
        # the message names a key that was given, or one that a given key disagrees with
        assert any(n in msg for n in named) or any(f"{s}." in msg for s in SECTIONS), msg
        assert len(msg) < 400
        return
    for section, params in schema.SECTIONS.items():
        for p in params:
            v = sc[section][p.name]
            if (section, p.name) == ("waves", "current_profile"):
                assert v in range(5)
                continue
            assert _is_valid(p, v), (section, p.name, v)


def test_wrong_types_are_refused_not_converted():
    for raw, key in [({"hull": {"mass": True}}, "hull.mass"), ({"run": {"displaced_kinematics": "false"}},
                                                                "run.displaced_kinematics"),
                     ({"run": {"displaced_kinematics": "no"}}, "run.displaced_kinematics"),
                     ({"waves": {"seed": "abc"}}, "waves.seed"), ({"waves": {"n_components": 200.5}},
                                                                 "waves.n_components"),
                     ({"tendon": {"length": [470]}}, "tendon.length")]:
        with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
            scenario_from_data(raw)


def test_the_same_key_in_two_sections_is_told_apart():
    with pytest.raises(ScenarioError, match=r"hull\.length = 2000\.0 m is out of range"):
        scenario_from_data({"hull": {"length": 2000.0}})
    with pytest.raises(ScenarioError, match=r"tendon\.length = -1\.0 m is out of range"):
        scenario_from_data({"tendon": {"length": -1.0}})
    with pytest.raises(ScenarioError, match=r"tendon\.inner_diameter = 0\.7 m"):
        scenario_from_data({"tendon": {"inner_diameter": 0.7}})


def test_seeds_fit_the_32_bit_fmi_integer_or_are_refused():
    assert scenario_from_data({"waves": {"seed": 2**31 - 1}})["waves"]["seed"] == 2**31 - 1
    for seed in (2**31, 2**32 + 1, -1):
        with pytest.raises(ScenarioError, match=r"waves\.seed .* allowed an integer in \[0, 2147483647\]"):
            scenario_from_data({"waves": {"seed": seed}})


def test_step_settings_that_cannot_be_honoured_are_refused():
    cases = [({"run": {"macro_step": 0.5, "duration": 0.2}}, "run.macro_step = 0.5 s is longer than the run"),
             ({"run": {"macro_step": 0.03}}, "run.output_interval = 0.1 s cannot be honoured"),
             ({"run": {"duration": 10.01}}, "run.duration = 10.01 s cannot be honoured"),
             ({"run": {"shape_interval": 0.125}}, "run.shape_interval = 0.125 s cannot be honoured"),
             # 4e10 rows of tendon_shape.csv once passed: a snapshot is one row per node
             ({"run": {"duration": 1e6, "macro_step": 1.0, "output_interval": 1.0, "shape_interval": 1.0},
               "hull": {"max_substep": 0.5}, "tendon": {"max_substep": 0.5}},
              "run.shape_interval = 1.0 s costs too much"),
             ({"run": {"duration": 3600.0, "shape_interval": 0.05}, "build": {"tendon_nodes": 200}},
              "run.shape_interval = 0.05 s costs too much"),
             ({"run": {"macro_step": 5.0}}, "run.macro_step = 5.0 s is out of range"),
             ({"tendon": {"max_substep": 1e-300}}, "tendon.max_substep = 1e-300 s is out of range"),
             ({"tendon": {"max_substep": 1e-6}, "run": {"duration": 1e6}}, "tendon.max_substep = 1e-06 s costs too much"),
             ({"waves": {"n_components": 10**9}}, "waves.n_components = 1000000000 is out of range"),
             ({"run": {"duration": math.inf}}, "run.duration = inf s is not finite"),
             # the tendon's displaced kinematics where no wave loads the tendon: accepted and ignored before
             ({"run": {"displaced_kinematics": True}, "tendon": {"model": "spring"}},
              "run.displaced_kinematics = True is not used"),
             ({"run": {"displaced_kinematics": True, "forcing": "hull"}}, "run.displaced_kinematics = True is not used"),
             ({"hull": {"inner_diameter": 20.0}}, "hull.inner_diameter = 20.0 m is not used"),
             ({"run": {"initial_offset": math.nan}}, "run.initial_offset = nan m is not finite")]
    for raw, msg in cases:
        with pytest.raises(ScenarioError) as exc:
            scenario_from_data(raw)
        assert msg in str(exc.value), str(exc.value)


def test_a_coarse_step_runs_with_a_warning_that_gives_the_number():
    sc = scenario_from_data({"run": {"macro_step": 0.2, "output_interval": 0.2}})
    (w,) = step_warnings(sc)
    assert "5 steps per period of the shortest wave (1 s" in w
    assert not step_warnings(load_scenario("case1"))
    assert not step_warnings(scenario_from_data({"run": {"macro_step": 0.2, "output_interval": 0.2,
                                                         "forcing": "none"}}))


def test_the_sea_and_the_static_equilibrium_are_checked_before_any_fmu(tmp_path, capsys):
    empty = tmp_path / "no-fmus"
    empty.mkdir()
    cases = [
        ("[waves]\nspectrum = 'bretschneider'\n", "waves.spectrum = 'bretschneider' is not a known choice"),
        ("[waves]\nspectrum = 'jonswap'\nTp = 0.5\nHs = 0.01\n", "waves.omega_max"),
        ("[waves]\nspectrum = 'jonswap'\nTp = 3.0\nHs = 15.0\n", "waves.Hs = 15.0 m is too steep for its peak period"),
        # the tables carry the scalars' bounds, and every pair is two finite numbers
        ("[waves]\ncurrent_profile = 4\ncurrent_table = '0:1 100:25'\n", "speeds in [-10, 10] m/s, as current_speed"),
        ("[waves]\ncurrent_profile = 4\ncurrent_table = '0:nan 100:0'\n", "waves.current_table = '0:nan 100:0' is not finite"),
        ("[waves]\nspectrum = 'table'\nTp = 0.0\nHs = 0.0\nspectrum_table = '0.05:1 0.1:2:3 0.15:1'\n",
         "holds '0.1:2:3': allowed pairs f:S (Hz, m2/Hz) of two finite numbers"),
        ("[waves]\nspectrum = 'jonswap'\ngamma = 0.5\n", "waves.gamma = 0.5 is out of range"),
        ("[waves]\ngamma = 2.0\n", "waves.gamma = 2.0 applies to jonswap only"),
        ("[waves]\nTp = 12.0\n", "waves.Tp = 12.0 s applies to jonswap only"),
        ("[hull]\nmass = 1e9\n", "hull.max_pitch = 1.4 rad leaves no stable equilibrium: allowed a hull that "
                                 "floats stably below it (none for hull.mass = 1e+09 kg"),
        ("[hull]\nmass = 5.5e6\ninertia_cm = 1e9\ncm_height = 1.0\n", "hull.mass = 5500000.0 kg sinks the hull"),
    ]
    for text, msg in cases:
        f = tmp_path / "s.toml"
        f.write_text(text)
        # the FMU folder is empty: a scenario error first proves the FMUs were never looked for
        assert main(["run", str(f), "--fmu-dir", str(empty), "--quiet", "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and msg in err[0], err


def test_messages_name_the_file(tmp_path):
    f = tmp_path / "latin1.toml"
    f.write_bytes("[scenario]\ndescription = 'caf\xe9'\n".encode("latin-1"))
    with pytest.raises(ScenarioError, match=r"latin1\.toml: not UTF-8 text"):
        load_scenario(str(f))
    with pytest.raises(ScenarioError, match=r"unknown scenario 'x{60}'\.\.\. \(300 characters\)"):
        load_scenario("x" * 300)


def test_json_schema_lists_every_key_with_its_bounds():
    js = schema.json_schema()
    props = {s: js["$defs"][f"{s}_section"]["properties"] for s in SECTIONS}
    assert set(props["hull"]) == set(DEFAULTS["hull"]) and set(props["run"]) == set(DEFAULTS["run"])
    seed = props["waves"]["seed"]
    assert seed["maximum"] == 2**31 - 1 and seed["minimum"] == 0
    assert props["hull"]["length"]["exclusiveMinimum"] == 0 and props["hull"]["length"]["maximum"] == 1000


# ------------------------------------------------------------------ generated runs, end to end
@st.composite
def runnable(draw):
    return {"waves": {"Hs": draw(st.floats(0.0, 12.0)), "seed": draw(st.integers(0, 2**31 - 1)),
                      "spectrum": draw(st.sampled_from(["pierson-moskowitz", "jonswap"])),
                      "n_components": draw(st.integers(1, 300))},
            "hull": {"CD": draw(st.floats(0.0, 10.0)), "max_pitch": draw(st.floats(0.05, 1.5)),
                     "added_mass": draw(st.sampled_from(["strip", "lumped", "scaled", "none"]))},
            "tendon": {"model": draw(st.sampled_from(["beam", "spring"]))},
            "run": {"duration": 1.0, "macro_step": 0.05, "output_interval": 0.1,
                    "forcing": draw(st.sampled_from(["none", "hull", "all"])),
                    "initial_offset": draw(st.floats(-20.0, 20.0))}}


def _toml(raw: dict) -> str:
    out = []
    for section, d in raw.items():
        out.append(f"[{section}]")
        out += [f"{k} = {json.dumps(v)}" for k, v in d.items() if v is not None]
    return "\n".join(out) + "\n"


@pytest.mark.slow
@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(raw=runnable())
def test_generated_runs_complete_or_stop_in_range_with_their_own_rows(raw, built_fmus, tmp_path, capsys):
    f = tmp_path / "gen.toml"
    f.write_text(_toml(raw))
    out = tmp_path / "out"
    (out / "timeseries.csv").parent.mkdir(exist_ok=True)
    (out / "timeseries.csv").write_text("time_s\n99\n")      # an earlier run's rows: never reported as kept
    code = main(["run", str(f), "--fmu-dir", str(built_fmus["waves"].parent), "--quiet", "--out", str(out)])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip() and "warning" not in ln]
    assert code in (0, 1, 2), err
    event(f"exit {code}")
    if code == 2:
        assert len(err) == 1
        return
    doc = json.loads((out / "run.json").read_text())
    d = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    t = np.atleast_1d(d["time_s"])
    assert t.max() <= doc["end_time_s"] + 1e-9 and 99.0 not in t
    if code == 0:
        assert doc["status"] == "completed" and t[-1] == pytest.approx(1.0)
    else:
        assert doc["status"] == "failed" and "t = " in doc["message"] and len(err) == 1


@pytest.mark.parametrize("model,key,value", [("beam", "EA", 4e9), ("spring", "CD", 2.0),
                                             ("spring", "youngs_modulus", 1.0e11), ("spring", "max_substep", 0.01)])
def test_a_tendon_key_the_model_does_not_read_is_refused(model, key, value):
    """Every [tendon] key is read by the chosen model or keeps its default: the inextensible beam refuses
    the spring's EA, the massless spring the beam's section, drag and integrator keys, each in one line
    naming the key and the model (the keys each model reads are its parameter declarations)."""
    with pytest.raises(ScenarioError, match=rf"tendon\.{key} = .* is not used: .*tendon\.model = '{model}'"):
        load_scenario("case1").with_overrides({"tendon": {"model": model, key: value}})
    other = "spring" if model == "beam" else "beam"
    load_scenario("case1").with_overrides({"tendon": {"model": other, key: value}})


def test_the_cli_refuses_ea_with_the_beam(tmp_path):
    import subprocess
    import sys
    f = tmp_path / "ea.toml"
    f.write_text("[tendon]\nEA = 4e9\n")
    r = subprocess.run([sys.executable, "-m", "orchestrator.cli", "run", str(f), "--duration", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "tendon.EA = 4000000000.0 is not used" in r.stderr and "'beam'" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("key,value,hint", [("CA_body", 0.0, 'added_mass = "none"'),
                                            ("inertia_volume_scaling", True, '"scaled"')])
def test_retired_hull_keys_are_refused_with_a_hint(tmp_path, key, value, hint):
    """A scenario of an earlier version that sets the replaced added-mass keys is refused in one line
    that says what replaced them."""
    f = tmp_path / "old.toml"
    f.write_text(f"[hull]\n{key} = {str(value).lower()}\n")
    with pytest.raises(ScenarioError, match=f"hull.{key} was replaced by hull.added_mass") as err:
        load_scenario(str(f))
    assert hint in str(err.value) and "\n" not in str(err.value)


def test_gravity_and_water_density_have_one_home_that_every_model_reads():
    """hull.g, hull.water_density, tendon.g, tendon.water_density and waves.g could contradict each other:
    [environment] holds them once, each FMU gets them from there, and the old keys are refused with
    the hint."""
    for section, key in [("hull", "g"), ("hull", "water_density"), ("tendon", "g"), ("tendon", "water_density"),
                         ("waves", "g")]:
        with pytest.raises(ScenarioError, match=rf"{section}\.{key} moved to \[environment\] {key}"):
            scenario_from_data({section: {key: 9.8 if key == "g" else 1000.0}})
        with pytest.raises(ScenarioError, match=rf"{section}\.{key} moved to \[environment\] {key}"):
            load_scenario("case1").with_overrides({section: {key: 9.8 if key == "g" else 1000.0}})
    sc = scenario_from_data({"environment": {"g": 9.7, "water_density": 1020.0}})
    assert sc.hull_parameters()["g"] == sc.tendon_parameters()["g"] == sc.waves_parameters()["g"] == 9.7
    assert sc.hull_parameters()["water_density"] == sc.tendon_parameters()["water_density"] == 1020.0
    # and the physics follows: the tendon's net buoyancy (rho Ao - rhoT As) g and the sea's dispersion
    base = load_scenario("case1")
    assert sc.beam_properties().net_buoyancy != base.beam_properties().net_buoyancy
    from fmus.waves.sea_parameters import make_wave_field
    k = make_wave_field(sc.waves_parameters()).k
    assert np.all(k > make_wave_field(base.waves_parameters()).k)      # a smaller g: shorter waves at one frequency
