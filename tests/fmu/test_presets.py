"""The presets are SSP 1.0 parameter files: valid against the standard's
schema, the thesis's values with their sources, read back exactly, applied
in the documented order, and a bad file refused in one line that names it."""

from pathlib import Path

import pytest
from lxml import etree

from seatfmu.fmu import check_parameters, parameters, presets, ssv

SCHEMA_DIR = Path(__import__("pyssp_standard").__file__).parent / "resources"


@pytest.fixture(scope="module")
def schema():
    return etree.XMLSchema(etree.parse(str(SCHEMA_DIR / "SystemStructureParameterValues.xsd")))


def _valid(schema, path) -> bool:
    ok = schema.validate(etree.parse(str(path)))
    assert ok, f"{path}: {schema.error_log}"
    return ok


@pytest.mark.parametrize("name", sorted(presets.available()))
def test_shipped_preset_is_valid_ssp(name, schema):
    _valid(schema, presets.available()[name])


def test_the_thesis_presets_are_shipped():
    assert set(presets.seats()) == {"isri", "sifra"}
    assert set(presets.drivers()) == {"rigid", "one_dof", "two_dof", "four_dof", "four_dof_55kg", "four_dof_98kg"}
    assert tuple(presets.SEATS) == presets.seats() and tuple(presets.DRIVERS) == presets.drivers()


def test_every_value_has_the_fmus_type_unit_and_a_source():
    known = parameters.variables()
    for name, path in presets.available().items():
        root = etree.parse(str(path)).getroot()
        for entry in root.iter(f"{{{ssv.SSV}}}Parameter"):
            v = known[entry.get("name")]
            (value,) = [c for c in entry if isinstance(c.tag, str)]
            want = "Integer" if v.type == "Integer" else "Real"
            assert etree.QName(value).localname == want, (name, v.name)
            if want == "Real":
                assert value.get("unit") == v.unit, (name, v.name)
            source = entry.get("description", "")
            assert "Table 4.3" in source or "Table 2.3" in source or "our choice" in source \
                or "Boileau & Rakheja (1998)" in source \
                or v.name == "stiction_ratio" or v.name == "driver", (name, v.name, source)


def test_published_values():
    """Spot checks against the thesis (Table 4.3 stop spacing; Table 2.3:
    both body models carry the same 49.72 kg the impedance table lists)."""
    isri, sifra = presets.load("isri"), presets.load("sifra")
    assert 2 * isri["beta"] == pytest.approx(0.075) and 2 * sifra["beta"] == pytest.approx(0.100)
    one, two = presets.load("one_dof"), presets.load("two_dof")
    assert one["m0"] + one["m1"] == pytest.approx(49.72)
    assert two["m0"] + two["m1"] + two["m2"] == pytest.approx(49.72)
    assert presets.load("rigid")["m0"] == 56.2
    codes = parameters.codes("driver")
    assert [presets.load(d)["driver"] for d in ("rigid", "one_dof", "two_dof")] == \
        [codes["rigid"], codes["one_dof"], codes["two_dof"]]
    assert isri["damper_mount"] == parameters.codes("damper_mount")["variable_angle"]
    assert sifra["damper_mount"] == parameters.codes("damper_mount")["fixed_angle"]


@pytest.mark.parametrize("seat", ["isri", "sifra"])
@pytest.mark.parametrize("driver", ["rigid", "one_dof", "two_dof"])
def test_the_fmu_accepts_every_combination(seat, driver):
    p = check_parameters(presets.parameters(seat, driver))
    assert isinstance(p["driver"], int) and isinstance(p["damper_mount"], int)


def test_order_start_values_seat_driver_overrides(tmp_path):
    defaults = parameters.defaults()
    seat = ssv.write(tmp_path / "seat.ssv", {"m0": 1.0, "Kc": 1234.5}, "seat")  # m0 is the driver's to set
    p = presets.parameters(seat, "one_dof", {"K1": 7.0})
    assert p["Kc"] == 1234.5                     # the seat file over the start value
    assert p["m0"] == presets.load("one_dof")["m0"]  # the driver file over the seat file
    assert p["K1"] == 7.0                        # overrides over both
    assert p["FCD"] == defaults["FCD"]           # the start value where no file speaks
    assert presets.parameters(seat, None)["m0"] == 1.0
    assert presets.parameters("sifra", "two_dof", {"damper_mount": "variable_angle"})["damper_mount"] == 2


def test_write_then_read_is_exact_and_valid(tmp_path, schema):
    p = presets.parameters("sifra", "two_dof", {"FCD": 0.1 + 0.2, "Kc": 1e-7 / 3})
    path = ssv.write(tmp_path / "all.ssv", p, "all", "every parameter")
    _valid(schema, path)
    back = ssv.read(path)
    assert back == p and all(type(back[k]) is type(p[k]) for k in p)


def test_a_preset_path_equals_its_name(tmp_path):
    copy = tmp_path / "my_seat.ssv"
    copy.write_bytes(presets.available()["sifra"].read_bytes())
    assert presets.parameters(str(copy), "two_dof") == presets.parameters("sifra", "two_dof")


def _ssv(body: str, ns: str = ssv.SSV) -> str:
    return (f'<?xml version="1.0"?>\n<ssv:ParameterSet xmlns:ssv="{ns}" version="1.0" name="t">'
            f"<ssv:Parameters>{body}</ssv:Parameters></ssv:ParameterSet>")


@pytest.mark.parametrize("text,needle", [
    ("K1A = 4900", "not an XML file"),
    (_ssv('<ssv:Parameter name="K1A"><ssv:Real value="1"/></ssv:Parameter>', "http://example.com/ssv"),
     "not an SSP 1.0 parameter file"),
    (_ssv('<ssv:Parameter name="K1Z"><ssv:Real value="1"/></ssv:Parameter>'), "parameter 'K1Z': not a parameter"),
    (_ssv('<ssv:Parameter name="driver"><ssv:Real value="3"/></ssv:Parameter>'),
     "parameter 'driver': the FMU's parameter is Integer, the file gives Real"),
    (_ssv('<ssv:Parameter name="K1A"><ssv:Integer value="4900"/></ssv:Parameter>'),
     "parameter 'K1A': the FMU's parameter is Real, the file gives Integer"),
    (_ssv('<ssv:Parameter name="K1A"><ssv:Real value="soft"/></ssv:Parameter>'),
     "parameter 'K1A': value 'soft' is not a number"),
    (_ssv('<ssv:Parameter name="K1A"><ssv:Real value="NaN"/></ssv:Parameter>'), "K1A = nan must be finite"),
    (_ssv('<ssv:Parameter name="K1A"><ssv:Real value="-5"/></ssv:Parameter>'), "K1A = -5.0 is outside"),
    (_ssv('<ssv:Parameter name="K1A"><ssv:Real value="5" unit="N/mm"/></ssv:Parameter>'),
     "parameter 'K1A': unit 'N/mm', the FMU's is 'N/m'"),
    (_ssv('<ssv:Parameter name="driver"><ssv:Integer value="9"/></ssv:Parameter>'), "driver = 9 is outside [1, 4]"),
    (_ssv('<ssv:Parameter name="ms"><ssv:Real value="1"/></ssv:Parameter>'
          '<ssv:Parameter name="ms"><ssv:Real value="2"/></ssv:Parameter>'), "parameter 'ms': given twice"),
])
def test_a_bad_file_is_refused_naming_file_and_parameter(text, needle, tmp_path):
    path = tmp_path / "bad.ssv"
    path.write_text(text)
    with pytest.raises(ssv.SSVError) as info:
        ssv.read(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and needle in message and "\n" not in message, message


def test_unknown_names_are_refused():
    with pytest.raises(ValueError, match="unknown seat 'recaro'"):
        presets.parameters("recaro")
    with pytest.raises(ValueError, match="'sifra' is not a driver preset"):
        presets.parameters("isri", "sifra")
    with pytest.raises(ssv.SSVError, match="no such file"):
        presets.parameters("/nonexistent/seat.ssv")

