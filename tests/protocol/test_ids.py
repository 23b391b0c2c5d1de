from auv_npc.protocol import ids
from auv_npc.protocol.mavlink import mav


def test_the_plain_numbers_are_the_dialects() -> None:
    for name, value in vars(ids).items():
        prefixes = ("MAV_CMD_", "MAV_RESULT_", "MAV_TYPE_", "MAV_AUTOPILOT_", "MAV_STATE_", "MSG_ID_")
        prefixes += ("MAV_SEVERITY_",)
        if name.startswith(prefixes) and not name.endswith("_NAMES"):
            wire = name.replace("MSG_ID_", "MAVLINK_MSG_ID_")
            assert getattr(mav, wire) == value, name


def test_every_ardusub_mode_has_its_name() -> None:
    dialect = {k: e.name.removeprefix("SUB_MODE_") for k, e in mav.enums["SUB_MODE"].items() if k != 22}
    assert {k: v.replace("_", "") for k, v in ids.SUB_MODE_NAMES.items()} == {
        k: v.replace("_", "") for k, v in dialect.items()
    }
    assert ids.mode_name(19) == "MANUAL" and ids.mode_name(5) == "mode 5"  # ArduSub has no mode 5
