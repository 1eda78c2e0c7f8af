"""Scenarios as dicts and YAML: the same format, defaults and messages as files."""
import pytest

import chaostrack as ct


def test_every_shipped_scenario_round_trips_dict_yaml_scenario(shipped):
    files = sorted(shipped.glob("*.yaml"))
    assert len(files) > 20
    for path in files:
        s = ct.load_scenario(str(path))
        d = s.to_dict()
        again = ct.Scenario.from_dict(d, s.base_directory)
        assert again.to_yaml() == s.to_yaml(), path.name
        assert ct.Scenario.from_yaml(again.to_yaml(), s.base_directory).to_dict() == d, path.name


def test_a_dict_gets_every_default_written_out():
    s = ct.Scenario.from_dict({"name": "lz", "source": {"type": "lorenz"}})
    d = s.to_dict()
    assert d["source"]["sigma"] == 10 and d["source"]["r"] == 28
    assert [p["type"] for p in d["predictors"]] == ["persistence", "cv-kalman", "ca-kalman"]


def test_a_bad_key_is_a_scenario_error_with_the_loaders_suggestion():
    with pytest.raises(ct.ScenarioError, match=r"unknown key 'samplng' in the scenario "
                                                r"\(did you mean 'sampling'\?\)"):
        ct.Scenario.from_dict({"name": "t", "samplng": 3, "source": {"type": "lorenz"}})
    assert issubclass(ct.ScenarioError, ValueError)
    with pytest.raises(ct.ScenarioError, match=r"unknown predictor type 'cv-kalmn'.*did you mean "
                                                r"'cv-kalman'"):
        ct.Scenario.from_dict({"source": {"type": "lorenz"}, "predictors": [{"type": "cv-kalmn"}]})
    with pytest.raises(TypeError, match="not <object"):
        ct.Scenario.from_dict({"name": object()})
