from pathlib import Path

import pytest
import yaml

from service.config import MODE_SECTIONS, DaemonConfig, dump_config, load_config
from service.config_schema import ConfigError
from tests.helpers import REPO

ROOT = REPO


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "config.yaml"
    path.write_text(text)
    return path


def test_default_file_matches_the_built_in_defaults():
    assert load_config(ROOT / "config" / "default.yaml") == DaemonConfig()


def test_empty_file_gives_defaults(tmp_path):
    assert load_config(write(tmp_path, "")) == DaemonConfig()


@pytest.mark.parametrize("text, key", [
    ("control:\n  physics_rate: 1000\n", "control.physics_rate"),
    ("colour: blue\n", "colour"),
    ("control:\n  watchdog_timeout_s: fast\n", "control.watchdog_timeout_s"),
    ("control:\n  physics_rate_hz: 1000.5\n", "control.physics_rate_hz"),
    ("control:\n  require_operator: 1\n", "control.require_operator"),
    ("robot:\n  cartesian:\n    max_velocity: 5.0\n", "robot.cartesian.max_velocity"),
    ("robot:\n  workspace:\n    min: [0, 0]\n", "robot.workspace.min"),
    ("command:\n  out_of_workspace: ignore\n", "command.out_of_workspace"),
    ("policy:\n  strength: 1.5\n", "policy.strength"),
    ("robot:\n  home: [0, 0, 0, 0, 0, 0, 0]\n", "robot.home[3]"),
    ("zenoh: [1, 2]\n", "zenoh"),
    ("control:\n  operator_policy: first\n", "control.operator_policy"),
    ("command:\n  max_age_s: -1\n", "command.max_age_s"),
    ("policy:\n  max_offset_m: 0\n", "policy.max_offset_m"),
    ("recording:\n  max_total_mb: -5\n", "recording.max_total_mb"),
    ("robot:\n  joints:\n    max_jerk: [1, 2]\n", "robot.joints.max_jerk"),
    ("control:\n  wait: spin\n", "control.wait"),
    ("control:\n  cpus: [1, 1]\n", "control.cpus"),
    ("control:\n  cpus: [-1]\n", "control.cpus"),
    ("control:\n  cpus: [1]\n  isolation: thread\n", "control.cpus"),
    ("control:\n  wait: nap\n", "control.wait"),
    ("policy:\n  rate_hz: 50\n", "policy.worker_prewarm_ms"),  # the default 3 ms is over a tenth of 20 ms
    ("policy:\n  worker_prewarm_ms: -1\n", "policy.worker_prewarm_ms"),
])
def test_bad_values_name_the_key(tmp_path, text, key):
    with pytest.raises(ConfigError) as error:
        load_config(write(tmp_path, text))
    assert f"'{key}'" in str(error.value)


def test_invalid_yaml_and_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(write(tmp_path, "control: [unclosed\n"))
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(tmp_path / "absent.yaml")


def test_values_are_applied(tmp_path):
    config = load_config(write(tmp_path, "control:\n  physics_rate_hz: 500\n  watchdog_timeout_s: 0.25\n"))
    assert config.control.physics_rate_hz == 500
    assert config.control.watchdog_timeout_s == 0.25


def test_overrides_go_through_the_same_validation(tmp_path):
    config = load_config(write(tmp_path, "control:\n  physics_rate_hz: 500\n"),
                         ["control.watchdog_timeout_s=0.25", "policy.styles=[calm]", "command.max_age_s=null"])
    assert config.control.physics_rate_hz == 500 and config.control.watchdog_timeout_s == 0.25
    assert config.policy.styles == ["calm"] and config.command.max_age_s is None
    for override, key in (("control.watchdog_timeout_s=99", "control.watchdog_timeout_s"),
                          ("control.colour=blue", "control.colour"),
                          ("robot.cartesian.wall_deceleration_share=0", "robot.cartesian.wall_deceleration_share"),
                          ("control.physics_rate_hz.x=1", "control.physics_rate_hz")):
        with pytest.raises(ConfigError, match=f"'{key}'"):
            load_config(None, [override])
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        load_config(None, ["control.watchdog_timeout_s"])


def test_a_panda_only_section_is_ignored_for_teo_and_validated_for_the_panda(tmp_path, caplog):
    bad_joints = "robot:\n  model: {model}\n  joints:\n    max_jerk: [1, 2]\n"
    with pytest.raises(ConfigError, match="'robot.joints.max_jerk'"):
        load_config(write(tmp_path, bad_joints.format(model="panda")))
    teo = load_config(write(tmp_path, bad_joints.format(model="teo") + "paint:\n  seed: 7\npolicy:\n  strength: 9\n"))
    assert teo.mode == "paint" and teo.paint.seed == 7
    assert teo.robot.joints == DaemonConfig().robot.joints and teo.policy == DaemonConfig().policy
    assert "'robot.joints' is ignored" in caplog.text and "'policy' is ignored" in caplog.text
    # and the other way round: a TEO section in a Panda config is not validated
    panda = load_config(write(tmp_path, "paint:\n  seed: -1\niron:\n  max_push_s: 0\n"))
    assert panda.mode == "teleop" and panda.paint == DaemonConfig().paint
    with pytest.raises(ConfigError, match="'paint.seed'"):
        load_config(write(tmp_path, "robot:\n  model: teo\npaint:\n  seed: -1\n"))
    assert load_config(None, ["robot.model=teo", "teo.scene=iron"]).mode == "iron"
    with pytest.raises(ConfigError, match="'teo.scene'"):
        load_config(None, ["robot.model=teo", "teo.scene=cook"])


@pytest.mark.parametrize("name", ["default.yaml", "teo-paint.yaml", "teo-iron.yaml"])
def test_the_dumped_effective_config_reads_back_the_same(tmp_path, name):
    config = load_config(ROOT / "config" / name, ["recording.rate_hz=42"])
    text = dump_config(config)
    assert load_config(write(tmp_path, text)) == config
    data = yaml.safe_load(text)
    assert ("joints" in data["robot"]) == ("policy" in data) == (config.mode == "teleop")
    assert ("paint" in data) == (config.mode == "paint") and ("iron" in data) == (config.mode == "iron")


def test_every_mode_scoped_key_is_a_config_field():
    for dotted in MODE_SECTIONS:
        node = DaemonConfig()
        for part in dotted.split("."):
            assert hasattr(node, part), dotted
            node = getattr(node, part)


@pytest.mark.parametrize("name", ["default.yaml", "teo-paint.yaml", "teo-iron.yaml", "teleop-own-cpu.yaml"])
def test_the_shipped_files_load_without_warnings(name, caplog):
    load_config(ROOT / "config" / name)
    assert not [r for r in caplog.records if r.levelname == "WARNING"], caplog.text
