"""Write tests/data/mhkit_spectra.npz: MHKiT's wave spectra (mhkit.wave.resource, v1.1.2) on a grid, for
tests/test_waves_spectra.py to compare ours with. MHKiT is not a dependency of this project (its
import needs scikit-learn and statsmodels besides); run this in an environment that has it:

    python -m venv /tmp/mhkit && /tmp/mhkit/bin/pip install mhkit scikit-learn statsmodels
    /tmp/mhkit/bin/python tests/data/record_mhkit_reference.py
"""
from pathlib import Path

import mhkit
import numpy as np
from mhkit.wave import resource

f = np.linspace(0.005, 1.0, 400)                       # Hz
cases = {  # name: (kind, Tp [s], Hs [m], gamma or None: IEC/DNV default)
    "pm_hs9": ("pm", 15.011, 9.0, None),               # the paper's PM of Hs 9 m peaks at 15.01 s
    "jonswap_hs6_tp12_g3.3": ("jonswap", 12.0, 6.0, 3.3),
    "jonswap_hs6_tp12_g1": ("jonswap", 12.0, 6.0, 1.0),
    "jonswap_hs9_tp12_default": ("jonswap", 12.0, 9.0, None),
    "jonswap_hs4_tp9_default": ("jonswap", 9.0, 4.0, None),
}
out = {"f_Hz": f, "mhkit_version": np.array(mhkit.__version__)}
for name, (kind, tp, hs, gamma) in cases.items():
    if kind == "pm":
        S = resource.pierson_moskowitz_spectrum(f, tp, hs, to_pandas=True)
    else:
        S = resource.jonswap_spectrum(f, tp, hs, gamma=gamma, to_pandas=True)
    out[name] = np.asarray(S, float).ravel()
    out[name + "_params"] = np.array([tp, hs, np.nan if gamma is None else gamma])
np.savez(Path(__file__).with_name("mhkit_spectra.npz"), **out)
print({k: v.shape for k, v in out.items()})
