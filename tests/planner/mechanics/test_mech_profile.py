"""The hardware profile: defaults, the bundled prototype file, validation, round trip."""

from __future__ import annotations

import json

import pytest

from chainfold.assets import bundled_path
from chainfold.planner.errors import InputError
from chainfold.planner.files import read_profile, write_profile
from chainfold.planner.mechanics.profile import HardwareProfile


def test_bundled_rated_wire_is_the_default_and_prototype_the_printed_pull():
    path = bundled_path("profiles", "rated-wire")
    assert path is not None, "assets/profiles/rated-wire.json is missing"
    assert read_profile(path) == HardwareProfile()
    assert json.loads(path.read_text()) == HardwareProfile().to_dict()
    printed = read_profile(bundled_path("profiles", "prototype"))
    assert printed.sma_force_n == 14.7
    assert printed.with_(sma_force_n=1.47, name=HardwareProfile().name) == HardwareProfile()


def test_defaults_follow_the_paper_circuit_and_the_rated_wire():
    p = HardwareProfile()
    assert (p.sma_force_n, p.sma_voltage_v, p.strap_resistance_ohm) == (1.47, 20.0, 48.83)
    # (20 - 5.6 - 0.7) / (48.83 + 2 * 0.05) = 280 mA, the paper's current at 20 V
    assert (20 - p.zener_v - p.diode_drop_v) / (p.strap_resistance_ohm + 2 * p.switch_on_ohm) == (
        pytest.approx(0.280, abs=1e-4)
    )
    for gone in ("sides_per_run", "diodes_in_series", "strap_cool_ms"):
        assert not hasattr(p, gone)
    assert p.spool_max_torque_nmm == 981.0 and p.motor_max_force_n == pytest.approx(49.05)


def test_round_trip_through_a_file(tmp_path):
    profile = HardwareProfile().with_(t_motor_per_particle_ms=56.0, name="fast")
    write_profile(profile, tmp_path / "p.json")
    assert read_profile(tmp_path / "p.json") == profile


def test_missing_fields_default():
    assert HardwareProfile.from_dict({"sma_force_n": 10.0}).t_sma_ms == 500.0


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"sma_forc_n": 1.0}, "unknown hardware profile field.*sma_forc_n"),
        ({"t_sma_ms": -1}, "t_sma_ms must be positive"),
        ({"t_sma_ms": "500"}, "t_sma_ms must be a number"),
        ({"t_sma_ms": True}, "t_sma_ms must be a number"),
        ({"unfold_particles": 2.5}, "unfold_particles must be a whole number"),
        ({"sma_angle_deg": 95.0}, "sma_angle_deg must be below 90"),
        ({"format": "chainfold-plan"}, "not a hardware profile"),
        ({"version": 7}, "unsupported hardware profile version"),
        ({"name": 3}, "name must be text"),
        ({"sides_per_run": 2}, "unknown hardware profile field.*sides_per_run"),
        ({"strap_cool_ms": 1000.0}, "unknown hardware profile field.*strap_cool_ms"),
        ({"strap_max_heat_fraction": 0.9}, "strap_max_heat_fraction must exceed 1"),
        ({"dead_centre_fraction": 1.0}, "dead_centre_fraction must be below 1"),
        ({"strap_relock_fraction": 1.5}, "strap_relock_fraction must be below 1"),
        ({"thread_friction": -0.1}, "thread_friction must be positive"),
        ({"supply_min_v": 6.2}, "must exceed the zener and diode drops .6.3 V."),
    ],
)
def test_bad_fields_are_named(data, message):
    with pytest.raises(InputError, match=message):
        HardwareProfile.from_dict(data)


def test_not_an_object():
    with pytest.raises(InputError, match="JSON object"):
        HardwareProfile.from_dict([1, 2])


def test_bad_file_names_the_file(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"t_reset_ms": 0}')
    with pytest.raises(InputError, match="bad.json.*t_reset_ms must be positive"):
        read_profile(path)


def test_power_phase_ends_past_dead_centre():
    # t_SMA + (1.25 * N * share * t_mot + 300) + 200 ms, share = 4 of 37.67 counts
    p = HardwareProfile()
    assert p.dead_centre_counts_for_edge(33.03) == 4  # ceil(0.1 * 37.67)
    assert p.dead_centre_counts_for_edge(5.0) == 2  # at least 2
    share = 4 / (113 / 3)
    assert p.power_request_ms(2) == pytest.approx(500 + (1.25 * 2 * share * 1050 + 300) + 200)
    assert p.power_request_ms(0) == 1000.0


def test_particles_per_run_follow_the_strap_heat_limit():
    # the hottest strap (20 V, R - 10 %) draws 311 mA: h_inf = 3.590, it reaches 2.6 after
    # -1000 ln(1 - 2.6 / 3.590) = 1287 ms; (1287 - 1000) // 139.4 = 2 particles per run
    p = HardwareProfile()
    assert p.power_on_limit_ms == pytest.approx(1287.4, abs=0.5)
    assert p.max_particles_per_run == 2
    # a longer device limit changes nothing; a higher heat limit allows more
    assert p.with_(max_power_on_ms=60000.0).max_particles_per_run == 2
    assert p.with_(strap_max_heat_fraction=3.0).max_particles_per_run == 5  # 1806 ms
    # the device limit still binds when it is the shorter
    assert p.with_(max_power_on_ms=1100.0).max_particles_per_run == 0
    # the current sense: 2500 mA / 311 mA = 8 straps per bus at most
    assert p.with_(strap_max_heat_fraction=3.5).max_particles_per_run == 8


def test_bus_configuration_is_checked():
    with pytest.raises(InputError, match="bus_configuration must be one of sequential, parallel"):
        HardwareProfile.from_dict({"bus_configuration": "serial"})
