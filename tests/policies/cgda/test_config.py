import pytest

from policies.cgda.config import CgdaConfig
from service.config_schema import ConfigError, build


def test_defaults_are_the_thesis_values():
    config = CgdaConfig()
    assert config.generalization.t_min_s == 10.0
    sst = config.optimizer.sst
    assert (sst.population, sst.tournament, sst.mutation_probability) == (10, 3, 0.6)
    assert (config.optimizer.pso.c1, config.optimizer.pso.c2) == (2.0, 2.0)
    assert config.optimizer.affg.max_granules == 3
    assert config.optimizer.fi.inherited_share == 0.55
    paint = config.paint
    assert (paint.plane_x, paint.cell_width, paint.cell_height, paint.threshold) == (0.6, 0.23, 0.13, 0.13)
    assert config.wax.diameter == 0.30


def test_config_builds_from_yaml_data_with_validation():
    config = build(CgdaConfig, {"optimizer": {"name": "pso", "sst": {"population": 20}},
                                "paint": {"threshold": 0.1}})
    assert config.optimizer.name == "pso" and config.optimizer.sst.population == 20 and config.paint.threshold == 0.1
    with pytest.raises(ConfigError, match="optimizer.sst.mutation_probability"):
        build(CgdaConfig, {"optimizer": {"sst": {"mutation_probability": 1.5}}})
    with pytest.raises(ConfigError, match="optimizer.name"):
        build(CgdaConfig, {"optimizer": {"name": "cma"}})
