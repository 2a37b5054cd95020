"""Cases: loaded as the loader reads them, edited key by key against the schema's ranges, written back,
and wrong values refused with the command line's own message."""

import pytest

import sift
from conftest import run_cli, tiny_case_text


def test_load_reads_sections_and_keys(tiny):
    case = sift.load_case(tiny)
    assert case.deck.name == "tiny"
    assert case.deck.aperture_x_mm == 3.5
    assert case.feed.diameters_mm == [2.0, 3.0, 4.0]
    assert case.run.seed == 7
    assert case["vibration.frequency_hz"] == 20
    # an optional key the file leaves out reads as its schema default
    absent = [k for k in sift.case_schema() if not k["required"] and k["default"] is not None
              and k["key"] not in case._data.get(k["section"], {})]
    assert absent, "the tiny case sets every optional key: pick another case"
    k = absent[0]
    assert case[k["field"]] == k["default"]


def test_unchanged_case_keeps_its_text(tiny):
    case = sift.load_case(tiny)
    assert case.to_toml() == tiny.read_text()


def test_edit_and_write_round_trip(tiny, tmp_path):
    case = sift.load_case(tiny)
    case.deck.aperture_y_mm = 7
    case.deck.bar_y_mm = 6.0
    case.deck.name = "tiny-ay7"
    out = tmp_path / "ay7.toml"
    case.write(out)
    back = sift.load_case(out)
    assert back.deck.aperture_y_mm == 7
    assert back.deck.name == "tiny-ay7"
    assert back.to_dict() == case.to_dict()
    # everything not edited is as it was
    original = sift.load_case(tiny).to_dict()
    for section, table in original.items():
        for key, value in table.items():
            if (section, key) not in {("deck", "aperture_y_mm"), ("deck", "bar_y_mm"), ("deck", "name")}:
                assert back[f"{section}.{key}"] == value


def _cli_message(exe, tmp_path, text):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    code, _, err = run_cli(exe, "simulate", bad, "-o", tmp_path / "bad.h5", check=False)
    assert code == 2
    return err.strip().splitlines()[-1].removeprefix("sift: error: ")


def test_out_of_range_on_set_is_the_loaders_message(exe, tiny, tmp_path):
    case = sift.load_case(tiny)
    with pytest.raises(sift.InputError) as e:
        case.deck.aperture_x_mm = 0
    assert isinstance(e.value, ValueError)
    assert e.value.field == "deck.aperture_x_mm"
    assert e.value.value == "0"
    assert e.value.allowed == "(0, 1000]"
    assert case.deck.aperture_x_mm == 3.5  # a refused value is not kept
    cli = _cli_message(exe, tmp_path, tiny_case_text().replace("aperture_x_mm = 3.5", "aperture_x_mm = 0"))
    assert str(e.value) == cli
    with pytest.raises(sift.InputError) as e:
        case.vibration.angle_deg = 181.5
    cli = _cli_message(exe, tmp_path, tiny_case_text().replace("angle_deg = 45", "angle_deg = 181.5"))
    assert str(e.value) == cli


def test_unknown_key_and_wrong_type(tiny):
    case = sift.load_case(tiny)
    with pytest.raises(sift.InputError) as e:
        case.deck.aperture_mm = 3
    assert e.value.field == "deck.aperture_mm"
    with pytest.raises(sift.InputError):
        case.run.seed = 1.5
    with pytest.raises(sift.InputError):
        case.deck.name = 3
    with pytest.raises(sift.InputError) as e:
        case.feed.diameters_mm = [2.0, -1.0]
    assert e.value.field == "feed.diameters_mm[1]"


def test_rules_across_keys_are_checked_on_write(exe, tiny, tmp_path):
    case = sift.load_case(tiny)
    case.feed.mass_fractions = [0.5, 0.3, 0.3]  # each in range, the sum is not 1
    out = tmp_path / "sum.toml"
    with pytest.raises(sift.InputError) as e:
        case.write(out)
    assert e.value.field == "feed.mass_fractions"
    assert not out.exists()
    cli = _cli_message(exe, tmp_path, tiny_case_text().replace("[0.4, 0.3, 0.3]", "[0.5, 0.3, 0.3]"))
    assert str(e.value) == cli


def test_load_errors(tmp_path):
    with pytest.raises(sift.InputError) as e:
        sift.load_case(tmp_path / "missing.toml")
    assert e.value.value == str(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(tiny_case_text().replace("incline_deg = 15", "incline_deg = 60"))
    with pytest.raises(sift.InputError) as e:
        sift.load_case(bad)
    assert e.value.field == "deck.incline_deg"
    assert e.value.allowed == "[-45, 45]"


def test_a_bound_set_by_another_key(exe, tiny, tmp_path):
    case = sift.load_case(tiny)
    with pytest.raises(sift.InputError) as e:
        case.run.steady_from_s = 0.5  # the run ends at 0.4 s
    assert e.value.allowed == "[0, 0.4)"
    cli = _cli_message(exe, tmp_path, tiny_case_text().replace("steady_from_s = 0.1", "steady_from_s = 0.5"))
    assert str(e.value) == cli
    case.run.end_time_s = 1.0
    case.run.steady_from_s = 0.5  # allowed once the run is longer
    assert case.validate()["steady_from_s"] == 0.5
