from dataclasses import MISSING, dataclass

import pytest

from asmm.errors import InvalidInputError
from asmm.fields import describe, flags, format_value, int_list, setting, shown_default


@dataclass(frozen=True)
class _Toy:
    speed: float = setting(1.5, help="how fast", flag="--speed", unit="m/s")
    mode: str = setting("slow", help="the mode", flag="--mode", choices=("slow", "fast"))
    sizes: tuple = setting((1, 2, 3), help="sizes", shown=lambda sizes: f"{len(sizes)} sizes")
    plain: int = 3
    made: list = setting(help="made fresh", default_factory=lambda: [1, 2])


def test_a_setting_is_a_field_with_its_default_and_what_an_interface_shows():
    assert _Toy().speed == 1.5 and _Toy(speed=2.0).speed == 2.0  # an ordinary field
    s = describe(_Toy, "speed")
    assert (s.name, s.default, s.help, s.flag, s.unit, s.choices) == ("speed", 1.5, "how fast", "--speed", "m/s", None)
    assert describe(_Toy, "mode").choices == ("slow", "fast")
    assert describe(_Toy, "made").default == [1, 2]  # a default factory is called


def test_describe_names_the_settings_of_a_class_when_asked_for_another_name():
    with pytest.raises(InvalidInputError, match=r"name must be a setting of _Toy \(speed, mode, sizes, made\), got 'plain'"):
        describe(_Toy, "plain")
    with pytest.raises(InvalidInputError, match="got 'nothing'"):
        describe(_Toy, "nothing")


def test_a_setting_needs_a_help_and_a_flag_like_an_option():
    with pytest.raises(InvalidInputError, match="help must be a non-empty text"):
        setting(1, help="")
    with pytest.raises(InvalidInputError, match="flag must be an option like '--tolerance', got 'speed'"):
        setting(1, help="x", flag="speed")
    assert setting(help="x").default is MISSING


def test_flags_gives_each_parameter_one_option():
    assert flags(_Toy) == {"speed": "--speed", "mode": "--mode"}

    @dataclass
    class Other:
        speed: float = setting(1.0, help="how fast", flag="--velocity")

    with pytest.raises(InvalidInputError, match="speed must have one flag, got --speed and --velocity"):
        flags(_Toy, Other)


@pytest.mark.parametrize("value, text", [(0.05, "0.05"), (2.0, "2"), (400, "400"), ("5%", "5%"), ((50, 300, 100), "50,300,100"),
                                         (True, "yes"), (None, "None")])
def test_values_are_shown_as_a_user_writes_them(value, text):
    assert format_value(value) == text


def test_the_shown_default_is_the_fields_own_or_its_description():
    assert shown_default(_Toy, "speed") == "1.5"
    assert shown_default(_Toy, "sizes") == "3 sizes"
    assert shown_default(_Toy, "speed", 3.0) == "3"  # another default of the same setting, shown the same way


def test_int_list_reads_comma_separated_integers():
    assert int_list("1000,5000,85000") == (1000, 5000, 85000)
    assert int_list("7") == (7,)
    with pytest.raises(InvalidInputError, match="expected comma-separated integers like 1000,5000,85000, got '50,x'"):
        int_list("50,x")
