"""The master side: builds FMUs, couples them through FMI, runs scenarios.

The Python API (``orchestrator.app.api``) is here too, loaded on first use::

    import orchestrator as tlp
    res = tlp.run("case1", run={"duration": 200.0})
    res.timeseries.hull_surge_m.std()
"""

_API = ("scenario", "run", "run_many", "open_results", "Results")
__all__ = list(_API)


def __getattr__(name):
    # lazily: `tlp-cosim --help` and the FMU builds need none of pandas, xarray or matplotlib
    if name in _API:
        from orchestrator.app import api
        return getattr(api, name)
    raise AttributeError(f"module 'orchestrator' has no attribute {name!r}")


def __dir__():
    # what a notebook's completion offers: the API, though it is loaded only on first use
    return sorted({*globals(), *_API})
