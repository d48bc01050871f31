"""Parameter files: loading, overrides and one clear message per invalid input."""

import pytest
import gallopkit
from gallopkit.parameters.messages import ParameterError
from gallopkit.parameters.yaml12 import load_yaml as _yaml_load
from gallopkit.parameters.overrides import apply_overrides
from gallopkit.parameters.validate import parse_params

from conftest import PAPER


def raw():
    return _yaml_load(PAPER.read_text())


def test_paper_file_is_the_papers_application(paper):
    c = paper.cable
    assert (c.length, c.tension, c.mass_per_length, c.width, c.inclination) == (215.11, 3.69e6, 98.6, 0.2, 20.0)
    assert isinstance(c.tension, float)  # PyYAML alone would read "3.69e6" as a string
    assert paper.dampers[0].position == 0.08 and paper.dampers[0].coefficient == "optimal"
    assert paper.aerodynamics.drag + paper.aerodynamics.lift_slope == pytest.approx(-1.48)
    assert paper.analysis.cases == ("1.i", "1.ii", "1.i.r", "1.ii.r", "2.ii", "2.iii")
    assert paper.analysis.wind_speed.values()[[0, -1]].tolist() == [0.0, 100.0]
    assert paper.analysis.wind_speed.values().size == 201


def test_params_are_frozen(paper):
    with pytest.raises(Exception):
        paper.cable.length = 1.0


def test_dotted_overrides_with_list_index(paper_path):
    p = gallopkit.load_params(paper_path, ["dampers.0.position=0.05", "cable.tension=4e6", "analysis.n_modes=3"])
    assert p.dampers[0].position == 0.05 and p.cable.tension == 4e6 and p.analysis.n_modes == 3
    p2 = gallopkit.load_params(paper_path, {"wind.profile": "uniform"})
    assert p2.wind.profile == "uniform"


def _err(overrides=None, mutate=None):
    data = apply_overrides(raw(), overrides)
    if mutate:
        mutate(data)
    with pytest.raises(ParameterError) as e:
        parse_params(data)
    return str(e.value)


@pytest.mark.parametrize(
    "override, pattern",
    [
        ("cable.length=0", r"cable\.length = 0: allowed is 0\.001 <= length <= 100000 \[m\]"),
        ("cable.length=-5", r"cable\.length = -5: allowed is 0\.001 <= length"),
        ("cable.tension=0", r"cable\.tension = 0: allowed is 1 <= tension <= 1e\+10 \[N\]"),
        ("cable.mass_per_length=-1", r"cable\.mass_per_length = -1: allowed is 0\.001 <= mass_per_length"),
        ("cable.tension=abc", r"cable\.tension = 'abc': .*number"),
        ("cable.tension=true", r"cable\.tension = True: .*number"),
        ("cable.length=.nan", r"cable\.length = nan: .*finite"),
        ("cable.length=.inf", r"cable\.length = inf: .*finite"),
        ("dampers.0.position=0", r"dampers\.0\.position = 0: allowed is 0 < position < 1"),
        ("dampers.0.position=1", r"dampers\.0\.position = 1: allowed is 0 < position < 1"),
        ("dampers.0.position=1.5", r"dampers\.0\.position = 1\.5: allowed is 0 < position < 1"),
        ("dampers.0.coefficient=-3", r"dampers\.0\.coefficient = -3: allowed is 'optimal', 'maximise' or 0 <= coefficient <= 1e\+12"),
        ("dampers.0.coefficient=best", r"dampers\.0\.coefficient = 'best': .*'optimal'"),
        ("dampers.0.plane=z", r"dampers\.0\.plane = 'z': .*'x' or 'y'"),
        ("analysis.cases=[1.i, 3.i]", r"analysis\.cases\.1 = '3\.i': .*'1\.i'.*'full'"),
        ("analysis.modal_method=galerkin", r"analysis\.modal_method = 'galerkin': .*'asymptotic', 'exact' or 'fe'"),
        ("analysis.n_modes=0", r"analysis\.n_modes = 0: allowed is 1 <= n_modes <= 400"),
        ("analysis.n_modes=2.5", r"analysis\.n_modes = 2\.5: .*integer"),
        ("analysis.wind_speed.stop=-10", r"analysis\.wind_speed\.stop = -10: allowed is 0 < stop <= 1000"),
        ("analysis.wind_speed.start=-1", r"analysis\.wind_speed\.start = -1: allowed is 0 <= start <= 1000"),
        ("analysis.wind_speed={start: 50, stop: 50, step: 1}", r"stop = 50.* must exceed start = 50.*empty"),
        ("analysis.wind_speed.step=0.3", r"step = 0\.3 must divide"),
        ("cable.colour=red", r"cable\.colour: unknown key 'colour' \(allowed keys: length, tension"),
        ("wind.profile=power", r"wind\.exponent is required for profile 'power'"),
        ("cable.structural_damping_ratio=1.2", r"cable\.structural_damping_ratio = 1\.2: allowed is 0 <= structural_damping_ratio < 1"),
    ],
)
def test_invalid_input_names_key_value_and_allowed(override, pattern):
    assert _err([override]) is not None
    import re

    assert re.search(pattern, _err([override])), _err([override])


def test_missing_key_is_named():
    assert _err(mutate=lambda d: d["cable"].pop("tension")) == "cable.tension: required key is missing"
    assert _err(mutate=lambda d: d.pop("analysis")) == "analysis: required key is missing"


def test_two_devices_at_one_point_in_one_direction_refused():
    def two(d):
        d["dampers"].append({"direction": 0.0, "position": 0.08, "coefficient": 1e5})

    assert "two devices at position 0.08 acting in the same direction" in _err(mutate=two)


def test_two_dampers_in_one_plane_are_allowed():
    d = raw()
    d["dampers"].append({"plane": "y", "position": 0.97, "coefficient": 1e5})
    assert [x.position for x in parse_params(d).dampers] == [0.08, 0.97]


def test_one_damper_per_plane_is_allowed():
    d = raw()
    d["dampers"].append({"plane": "x", "position": 0.1, "coefficient": 1e5})
    assert [x.plane for x in parse_params(d).dampers] == ["y", "x"]


def test_bad_override_syntax(paper_path):
    with pytest.raises(ParameterError, match="expected KEY=VALUE"):
        gallopkit.load_params(paper_path, ["cable.length"])
    with pytest.raises(ParameterError, match="index 3 is out of range; dampers has 1 item"):
        gallopkit.load_params(paper_path, ["dampers.3.position=0.1"])


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        gallopkit.load_params(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("cable: [1, 2\n")
    with pytest.raises(ParameterError, match="not valid YAML"):
        gallopkit.load_params(bad)


def test_log_profile_below_roughness_is_an_error(paper_path):
    pattern = r"cable\.anchorage_height = 0\.2: .*at or below wind\.roughness_length = 0\.3"
    with pytest.raises(ParameterError, match=pattern):  # refused when the file is read ...
        gallopkit.load_params(paper_path, ["cable.anchorage_height=0.2"])
    p = gallopkit.load_params(paper_path)
    bad = p.model_copy(update={"cable": p.cable.model_copy(update={"anchorage_height": 0.2})})
    with pytest.raises(ParameterError, match=pattern):  # ... and where pydantic does not validate
        gallopkit.critical_wind_speed(bad, "1.i")


@pytest.mark.parametrize(
    "args, pattern",
    [
        (["critical", "PAPER", "--set", "cable.tension=-1"], "cable.tension = -1"),
        (["modes", "PAPER", "--set", "dampers.0.position=2"], "dampers.0.position = 2"),
        (["critical", "PAPER", "--case", "4.x"], "case"),
        (["modes", "missing.yaml"], "does not exist"),
        (["modes", "PAPER", "--plane", "z"], "invalid choice"),
    ],
)
def test_cli_bad_input_exit_2_no_traceback(args, pattern, capsys):
    """In process (the console script's process-level behaviour, one line and status 2 with no
    traceback, is asserted once: tests/test_bad_input.py, test_subprocess_bad_input)."""
    from gallopkit.cli import main

    args = [str(PAPER) if a == "PAPER" else a for a in args]
    rc = main(args)
    out, err = capsys.readouterr()
    assert rc == 2
    assert "Traceback" not in err
    assert pattern in err
    assert len(err.strip().splitlines()) == 1
    assert out == ""


# ---------------------------------------------------------------------------------------
# The optional reference: block
def test_reference_block_is_optional_and_validated(paper):
    from gallopkit.parameters.overrides import with_overrides

    assert paper.reference is not None and paper.reference.critical_wind_speed["1.i"] == 70.0
    bare = paper.model_dump(mode="json")
    bare.pop("reference")
    from gallopkit.parameters.validate import parse_params

    assert parse_params(bare).reference is None  # files with today's keys keep working
    for key, value, pattern in (
            ("reference.critical_wind_speed", {"1.x": 70}, r"reference\.critical_wind_speed"),
            ("reference.critical_wind_speed", {"1.i": -1.0}, r"must be a wind speed"),
            ("reference.statements.coupling_without_damper", "maybe", r"coupling_without_damper"),
            ("reference.colour", "red", r"reference\.colour"),
            ("reference.source", "", r"reference\.source")):
        with pytest.raises(ParameterError, match=pattern):
            with_overrides(paper, {key: value})


def test_reference_block_follows_the_inputs_it_was_published_for(paper_path):
    p = gallopkit.load_params(paper_path)
    assert p.reference is not None and p.reference.critical_wind_speed
    # a method or grid override keeps it: the published values are what the method is compared with
    assert gallopkit.load_params(paper_path, ["analysis.modal_method=exact"]).reference == p.reference
    # another cable, damper or wind is not the published study: the block goes
    for key in ("cable.length=150", "dampers.0.position=0.05", "wind.air_density=1.2"):
        assert gallopkit.load_params(paper_path, [key]).reference is None, key
    from gallopkit.parameters.overrides import with_overrides

    assert with_overrides(p, {"dampers.0.stiffness": 1e4}).reference is None
    # other coefficients: only the statements keyed by their own coefficient set remain
    q = gallopkit.load_params(paper_path, ["aerodynamics.drag=1.0"])
    assert q.reference is not None and not q.reference.critical_wind_speed
    assert q.reference.statements.plane_coupling == p.reference.statements.plane_coupling
    assert not q.reference.statements.cases and not q.reference.statements.system_modes


def test_with_yaw_is_the_override_of_wind_yaw(paper):
    """with_yaw (the wind record alone revalidated) gives the study with_overrides gives, the
    reference block dropped, and refuses what it refuses in its words."""
    from gallopkit.parameters.overrides import with_overrides, with_yaw

    for yaw in (30.0, -90, 360.0):
        assert with_yaw(paper, yaw) == with_overrides(paper, {"wind.yaw": yaw})
    assert with_yaw(paper, 30.0).reference is None and paper.wind.yaw != 30.0  # the input kept
    angled = with_overrides(paper, {"wind.angle": 10.0})
    for p, yaw in ((paper, 400.0), (paper, float("nan")), (angled, 30.0)):
        with pytest.raises(ParameterError) as fast:
            with_yaw(p, yaw)
        with pytest.raises(ParameterError) as full:
            with_overrides(p, {"wind.yaw": yaw})
        assert str(fast.value) == str(full.value) and "wind.yaw" in str(fast.value)
