import pytest

from auv_npc.sitl.faults import Injection, injection_problem, parse_injection


def test_an_injection_is_kind_at_seconds() -> None:
    assert parse_injection("spike@100") == Injection("spike", 100.0)
    assert injection_problem(("spike@100", "reboot@0")) is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("spike", "expected KIND@SECONDS"),
        ("nosuch@5", "expected KIND@SECONDS"),
        ("spike@soon", "'soon' is not a time in seconds"),
        ("spike@-5", "the time must be >= 0 s and finite"),  # a typo: it would fire at the first step
        ("spike@inf", "the time must be >= 0 s and finite"),
        ("spike@nan", "the time must be >= 0 s and finite"),
    ],
)
def test_a_bad_injection_says_why(text: str, message: str) -> None:
    assert message in (injection_problem((text,)) or "")
