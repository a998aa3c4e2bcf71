"""The device panel's state machine: transitions, refusals, and what is enabled when."""

import pytest

from chainfold.app.web.device.state import (
    Control,
    DeviceUiState,
    InvalidTransition,
    Operation,
    Phase,
)

DISCONNECTED = DeviceUiState()
CONNECTED = DeviceUiState(Phase.CONNECTED)
FOLDING = DeviceUiState(Phase.BUSY, Operation.FOLD)
PAUSED = DeviceUiState(Phase.PAUSED, Operation.FOLD)


def test_a_session_from_connect_to_fold_to_disconnect():
    state = DISCONNECTED.start("connect")
    assert state == DeviceUiState(Phase.BUSY, Operation.CONNECT)
    state = state.finish(connected=True)
    assert state == CONNECTED
    state = state.start(Operation.FOLD)
    assert state == FOLDING
    state = state.pause()
    assert state == PAUSED
    state = state.resume()
    assert state == FOLDING
    assert state.finish(connected=True) == CONNECTED
    assert CONNECTED.start(Operation.DISCONNECT).finish(connected=False) == DISCONNECTED


def test_a_failed_connect_ends_disconnected():
    assert DISCONNECTED.start(Operation.CONNECT).finish(connected=False) == DISCONNECTED


def test_an_abort_while_paused_finishes_the_fold():
    assert PAUSED.finish(connected=True) == CONNECTED


@pytest.mark.parametrize(
    "operation",
    [Operation.DISCOVER, Operation.LOCALIZE, Operation.FOLD, Operation.UNFOLD],
)
def test_device_operations_need_a_connection(operation):
    with pytest.raises(InvalidTransition, match=f"cannot {operation} while disconnected"):
        DISCONNECTED.start(operation)


def test_one_operation_at_a_time():
    busy = CONNECTED.start(Operation.LOCALIZE)
    with pytest.raises(InvalidTransition, match="cannot fold while busy \\(localize running\\)"):
        busy.start(Operation.FOLD)
    with pytest.raises(InvalidTransition, match="cannot connect while connected"):
        CONNECTED.start(Operation.CONNECT)
    with pytest.raises(InvalidTransition, match="cannot unfold while paused"):
        PAUSED.start(Operation.UNFOLD)


def test_only_a_running_fold_pauses_and_only_a_paused_one_resumes():
    with pytest.raises(InvalidTransition, match="cannot pause"):
        CONNECTED.start(Operation.UNFOLD).pause()
    with pytest.raises(InvalidTransition, match="cannot pause"):
        PAUSED.pause()
    with pytest.raises(InvalidTransition, match="cannot resume while busy"):
        FOLDING.resume()
    with pytest.raises(InvalidTransition, match="nothing is running"):
        CONNECTED.finish(connected=True)


def test_inconsistent_states_are_refused():
    with pytest.raises(ValueError, match="phase busy with operation None"):
        DeviceUiState(Phase.BUSY)
    with pytest.raises(ValueError, match="only a fold can be paused"):
        DeviceUiState(Phase.PAUSED, Operation.UNFOLD)
    with pytest.raises(ValueError, match="operation connect"):
        DeviceUiState(Phase.CONNECTED, Operation.CONNECT)


def test_disconnected_offers_only_the_port_and_connect():
    assert DISCONNECTED.enabled(has_plan=True) == {Control.PORT, Control.SPEED, Control.CONNECT}
    assert not DISCONNECTED.connected


def test_connected_offers_the_operations_and_push_only_with_a_plan():
    idle = {
        Control.DISCONNECT,
        Control.DISCOVER,
        Control.LOCALIZE,
        Control.CALIBRATE,
        Control.UNFOLD,
        Control.EMERGENCY_STOP,
    }
    assert CONNECTED.enabled(has_plan=False) == idle
    assert CONNECTED.enabled(has_plan=True) == idle | {Control.PUSH}
    assert CONNECTED.connected


def test_a_running_fold_offers_pause_abort_and_emergency_stop():
    assert FOLDING.enabled(True) == {Control.PAUSE, Control.ABORT, Control.EMERGENCY_STOP}
    assert PAUSED.enabled(True) == {Control.RESUME, Control.ABORT, Control.EMERGENCY_STOP}


def test_other_operations_offer_only_the_emergency_stop():
    for operation in (Operation.DISCOVER, Operation.LOCALIZE, Operation.UNFOLD):
        busy = CONNECTED.start(operation)
        assert busy.enabled(True) == {Control.EMERGENCY_STOP} and busy.connected
    # While connecting there is no device to stop yet: nothing is enabled.
    connecting = DISCONNECTED.start(Operation.CONNECT)
    assert connecting.enabled(True) == frozenset() and not connecting.connected


def test_the_emergency_stop_is_enabled_whenever_a_device_is_open():
    states = [CONNECTED, FOLDING, PAUSED] + [
        CONNECTED.start(op)
        for op in (Operation.DISCOVER, Operation.LOCALIZE, Operation.UNFOLD, Operation.DISCONNECT)
    ]
    for state in states:
        assert Control.EMERGENCY_STOP in state.enabled(has_plan=False), state
