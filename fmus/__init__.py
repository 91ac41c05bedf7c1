"""Physics of the TLP co-simulation and the FMU adapters over it.

Each subpackage holds plain-numpy physics modules that know nothing of FMI
(``waves``, ``hull``, ``tendon``) and one thin ``pythonfmu`` adapter script
named ``tlp_<name>_fmu.py``. The adapters are the only modules here that
import ``pythonfmu`` (through :mod:`fmus.common.fmi_adapter`).
"""
