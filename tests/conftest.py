import pytest

from orchestrator.app.build import BuildConfig, build_all


@pytest.fixture(scope="session")
def build_config():
    return BuildConfig()


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory, build_config):
    """Every FMU of the checkout, built once per test session into a temporary folder."""
    out = tmp_path_factory.mktemp("fmus")
    return build_all(out, build_config, log=lambda *_: None)


@pytest.fixture(scope="session")
def fmu_dir(built_fmus):
    """The folder of those FMUs (``--fmu-dir``)."""
    return built_fmus["waves"].parent
