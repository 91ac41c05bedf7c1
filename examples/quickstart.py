"""Quick start from Python: Case 1 in calm water, then in a sea, with the results as pandas and xarray.

    python examples/quickstart.py [OUT_FOLDER]

In calm water the hull rests on its taut tendon: the top tension is the buoyancy of the submerged
column (the paper's volume factor f_V on it) less the hull's weight,
T = rho g f_V pi (D / 2)^2 (d - l) - M g, with d the water depth and l the tendon's length (the
inextensible beam keeps the hinge at x = l). The script checks the run against that number.
"""
import math
import sys
from pathlib import Path

import orchestrator as tlp

out = Path(sys.argv[1] if len(sys.argv) > 1 else "results/quickstart")

# 1. calm water: the static tension
calm = tlp.run("case1", out / "calm", overwrite=True, run={"duration": 10.0, "forcing": "none"})
h, t, env = calm.scenario["hull"], calm.scenario["tendon"], calm.scenario["environment"]
rho, g = env["water_density"], env["g"]
closed_form = (rho * g * h["volume_factor"] * math.pi * (h["outer_diameter"] / 2) ** 2
               * (h["water_depth"] - t["length"]) - h["mass"] * g)
tension = calm.timeseries["top_tension_N"]
print(f"calm water: top tension {tension.mean():.6g} N (closed form {closed_form:.6g} N), "
      f"drift over the run {tension.max() - tension.min():.3g} N")
assert calm.status == "completed"
assert abs(tension.mean() / closed_form - 1) < 1e-3, "the static tension is off its closed form"

# 2. a 200 s sea of Hs 6 m: statistics from the DataFrame, units from the Dataset
sea = tlp.run("case1", out / "sea", overwrite=True, waves={"Hs": 6.0}, run={"duration": 200.0})
ts = sea.timeseries[sea.timeseries.index >= sea.scenario["waves"]["ramp_time"]]
ds = sea.dataset
print(f"sea: {sea.status}; surge mean {ts.hull_surge_m.mean():.2f} {ds.hull_surge_m.units}, std "
      f"{ts.hull_surge_m.std():.2f} {ds.hull_surge_m.units}; least top tension {ts.top_tension_N.min() / 1e6:.1f} MN")
print(f"figure: {sea.folder / 'summary.png'}; data: {sea.folder / 'results.nc'}")
