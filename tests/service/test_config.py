from pathlib import Path

import pytest

from service.config import DaemonConfig, load_config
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
