"""The host link against a scripted device: resends, keep-alives both ways, the bound on
BUSY, typed errors, the stop, the handshake's takeover and version check."""

import threading
import time

import pytest

from chainfold.hardware.driver.client import Controller
from chainfold.hardware.driver.link import Link
from chainfold.hardware.errors import (
    DeviceFault,
    DeviceTimeout,
    EmergencyStopped,
    LinkError,
    ProtocolMismatch,
)
from chainfold.hardware.framing import KEEPALIVE, ReplyFrame, decode_command, encode_reply
from chainfold.hardware.protocol import Command, ReplyKind
from chainfold.hardware.settings import DriverSettings

SETTINGS = DriverSettings(reply_timeout_s=0.1, retries=3, silent_tries=2)


class ScriptedPort:
    """A port whose device answers each frame with ``respond(frame, count)``: [(delay_s, bytes)]."""

    port = "scripted"

    def __init__(self, respond):
        self.respond = respond
        self.frames = []
        self.alive = []  # when each ! ALIVE arrived (the device never answers one)
        self._queue = []  # (release time, bytes)
        self._lock = threading.Lock()

    def write(self, data):
        for line in bytes(data).split(b"\n"):
            if line:
                frame = decode_command(line)
                now = time.monotonic()
                if frame == KEEPALIVE:
                    self.alive.append(now)
                    continue
                self.frames.append(frame)
                with self._lock:
                    for delay, reply in self.respond(frame, len(self.frames)):
                        self._queue.append((now + delay, reply))
        return len(data)

    def flush(self):
        pass

    def _ready(self):
        now = time.monotonic()
        with self._lock:
            ready = [b for t, b in self._queue if t <= now]
            self._queue = [(t, b) for t, b in self._queue if t > now]
        return b"".join(ready)

    @property
    def in_waiting(self):
        return 0

    def read(self, size):
        data = self._ready()
        if not data:
            time.sleep(0.002)
        return data

    def reset_input_buffer(self):
        self._queue.clear()

    def close(self):
        pass


def ok(frame, *fields):
    return encode_reply(ReplyFrame(frame.seq, ReplyKind.OK, fields))


def test_a_corrupt_reply_makes_the_host_send_the_same_frame_again():
    def respond(frame, count):
        reply = ok(frame, "1")
        return [(0, reply.replace(b"OK", b"OJ") if count == 1 else reply)]

    port = ScriptedPort(respond)
    reply = Link(port, SETTINGS).command(Command.OW_RESET, 0)
    assert reply.fields == ("1",)
    assert len(port.frames) == 2 and port.frames[0] == port.frames[1]  # same number


def test_a_resend_request_is_honoured():
    def respond(frame, count):
        if count == 1:
            return [(0, encode_reply(ReplyFrame(None, ReplyKind.RESEND)))]
        return [(0, ok(frame))]

    port = ScriptedPort(respond)
    Link(port, SETTINGS).command(Command.STOP)
    assert len(port.frames) == 2


def test_busy_keep_alives_extend_the_wait_beyond_the_reply_timeout():
    def respond(frame, count):
        busy = encode_reply(ReplyFrame(frame.seq, ReplyKind.BUSY))
        return [(0.06 * i, busy) for i in range(1, 6)] + [(0.35, ok(frame))]

    port = ScriptedPort(respond)
    start = time.monotonic()
    Link(port, SETTINGS).command(Command.WAIT, 500)
    assert time.monotonic() - start >= 0.3
    assert len(port.frames) == 1  # never resent: the keep-alives arrived in time


def test_late_answers_to_other_numbers_are_ignored():
    def respond(frame, count):
        stale = encode_reply(ReplyFrame(frame.seq % 9000 + 7, ReplyKind.OK, ("old",)))
        return [(0, stale), (0.01, ok(frame, "new"))]

    assert Link(ScriptedPort(respond), SETTINGS).command(Command.ENCODER).fields == ("new",)


@pytest.mark.parametrize(
    ("fields", "error", "match"),
    [
        (("STALL", "enc=12"), DeviceFault, "STALL"),
        (("STOPPED",), EmergencyStopped, "emergency stop"),
        (("STOPPED", "host", "silent"), EmergencyStopped, "heard nothing from this host"),
        (("STOPPED", "taken", "over"), EmergencyStopped, "another host took the controller"),
    ],
)
def test_err_replies_become_typed_errors(fields, error, match):
    def respond(frame, count):
        return [(0, encode_reply(ReplyFrame(frame.seq, ReplyKind.ERR, fields)))]

    with pytest.raises(error, match=match) as caught:
        Link(ScriptedPort(respond), SETTINGS).command(Command.MOTOR, "FOLD", 1, 1, 1)
    assert caught.value.code == fields[0]
    assert caught.value.exit_code == 3


def test_a_silent_device_is_a_timeout_and_the_link_counts_as_lost():
    link = Link(ScriptedPort(lambda frame, count: []), SETTINGS)
    with pytest.raises(TimeoutError, match="no answer"):
        link.command(Command.HELLO)
    assert link.lost
    with pytest.raises(DeviceTimeout, match="earlier"):
        link.command(Command.STATUS)


def test_garbage_after_every_resend_is_a_link_error():
    settings = SETTINGS.with_(noisy_retries=SETTINGS.retries)
    link = Link(ScriptedPort(lambda frame, count: [(0, b"#garbage\n")]), settings)
    with pytest.raises(LinkError, match="after 4 tries"):
        link.command(Command.STATUS)


def test_a_noisy_live_line_gets_the_larger_resend_budget():
    """Garbled answers show the device alive: past ``retries``, up to ``noisy_retries``."""

    def respond(frame, count):
        if count <= 12:  # count is 1 for the first frame
            return [(0, b"#garbage\n")]
        return [(0, encode_reply(ReplyFrame(frame.seq, ReplyKind.OK, ("t=1",))))]

    link = Link(ScriptedPort(respond), SETTINGS.with_(noisy_retries=20))
    assert link.command(Command.STATUS).fields == ("t=1",)
    assert link.resends == 12 and link.frame_loss > 0.9


def test_a_reply_whose_newline_is_lost_is_sent_again_after_the_frame_gap():
    """Part of a line, then silence: the newline was lost; resend at once, not at the timeout."""

    def respond(frame, count):
        reply = encode_reply(ReplyFrame(frame.seq, ReplyKind.OK, ("t=2",)))
        return [(0, reply[:-1])] if count == 1 else [(0, reply)]

    link = Link(ScriptedPort(respond), SETTINGS.with_(reply_timeout_s=5.0))
    started = time.monotonic()
    assert link.command(Command.STATUS).fields == ("t=2",)
    assert time.monotonic() - started < 1.0 and link.resends == 1


def test_emergency_stop_is_written_at_once_from_another_thread():
    def respond(frame, count):
        if frame.seq is None:
            return [(0, encode_reply(ReplyFrame(None, ReplyKind.OK)))]
        return [(0.05 * i, encode_reply(ReplyFrame(frame.seq, ReplyKind.BUSY))) for i in range(20)]

    port = ScriptedPort(respond)
    link = Link(port, SETTINGS.with_(retries=1))
    timer = threading.Timer(0.1, link.emergency_stop)
    timer.start()
    with pytest.raises(DeviceTimeout):
        link.command(Command.WAIT, 10000)  # the scripted device never finishes
    timer.join()
    stops = [f for f in port.frames if f.seq is None]
    assert len(stops) == 3 and {f.name for f in stops} == {"STOP"}
    assert link.stop_acks >= 1


def busy_every(period_s, until_s, final=None):
    """A device that answers BUSY every ``period_s`` for ``until_s``, then ``final``."""

    def respond(frame, count):
        busy = encode_reply(ReplyFrame(frame.seq, ReplyKind.BUSY))
        steps = int(until_s / period_s)
        out = [(period_s * i, busy) for i in range(1, steps + 1)]
        return out + ([(until_s + 0.01, final(frame))] if final else [])

    return respond


@pytest.mark.slow  # waits real seconds
def test_the_host_sends_keep_alives_while_a_long_command_runs_and_none_otherwise():
    slow = busy_every(0.05, 1.3, ok)
    port = ScriptedPort(lambda f, n: [(0, ok(f))] if f.name == "STATUS" else slow(f, n))
    link = Link(port, SETTINGS)
    link.command(Command.STATUS)  # a quick one first: no keep-alive
    assert port.alive == []
    sent = time.monotonic()
    link.command(Command.WAIT, 1300, device_ms=1300)
    gaps = [b - a for a, b in zip([sent, *port.alive], port.alive, strict=False)]
    assert len(port.alive) == 2 and link.keepalives == 2
    assert all(0.45 <= gap <= 0.6 for gap in gaps), gaps  # every 0.5 s of host silence
    assert {f.name for f in port.frames} == {"STATUS", "WAIT"}  # no frame but ALIVE added


def test_a_device_that_answers_busy_forever_ends_in_a_timeout_within_the_bound():
    # BUSY for 3 s (the old link waited as long as BUSY came); bound: 0 ms + 0.4 s
    port = ScriptedPort(busy_every(0.05, 3.0))
    link = Link(port, SETTINGS.with_(busy_margin_s=0.4))
    started = time.monotonic()
    with pytest.raises(DeviceTimeout, match="kept answering BUSY to STATUS.*at most 0.4 s"):
        link.command(Command.STATUS)
    assert time.monotonic() - started < 0.7
    assert link.lost  # a stuck device: the next step is the emergency stop, not a command


@pytest.mark.slow  # waits real seconds
def test_the_bound_on_busy_grows_with_the_commands_own_device_time():
    port = ScriptedPort(busy_every(0.05, 0.9, ok))
    link = Link(port, SETTINGS.with_(busy_margin_s=0.4))
    link.command(Command.WAIT, 700, device_ms=700)  # bound 1.1 s: the 0.9 s run ends in it
    with pytest.raises(DeviceTimeout, match="BUSY"):
        link.command(Command.WAIT, 100, device_ms=100)  # bound 0.5 s


def hello_reply(frame, **fields):
    values = {"id": "chainfold-sim", "v": "3", "buses": "2", "pmax": "5000", "quiet": "1000"}
    values.update(fields)
    return ok(frame, *(f"{k}={v}" for k, v in values.items() if v is not None))


def test_hello_takes_over_a_device_busy_with_a_lost_hosts_command():
    """The device ends the old command first; its reply has the old number and is ignored."""

    def respond(frame, count):
        old = frame.seq % 9000 + 5
        return [
            (0, encode_reply(ReplyFrame(old, ReplyKind.BUSY))),
            (0.01, encode_reply(ReplyFrame(old, ReplyKind.ERR, ("STOPPED", "taken", "over")))),
            (0.02, hello_reply(frame, quiet="400")),
        ]

    port = ScriptedPort(respond)
    link = Link(port, SETTINGS)
    info = Controller(link).hello()
    assert (info.protocol, info.buses, info.quiet_ms) == (3, 2, 400.0)
    assert link.keepalive_s == 0.2  # half the device's quiet limit, below the setting's 0.5
    assert len(port.frames) == 1


def test_a_hello_that_drew_the_ended_commands_number_is_asked_again():
    def respond(frame, count):
        if count == 1:  # the new host's number happens to be the old command's
            stopped = ReplyFrame(frame.seq, ReplyKind.ERR, ("STOPPED", "taken", "over"))
            return [(0, encode_reply(stopped)), (0.01, hello_reply(frame))]
        return [(0, hello_reply(frame))]

    port = ScriptedPort(respond)
    assert Controller(Link(port, SETTINGS)).hello().protocol == 3
    assert [f.name for f in port.frames] == ["HELLO", "HELLO"]


@pytest.mark.parametrize(
    ("reply", "match"),
    [
        (lambda f: hello_reply(f, v="2"), "protocol version 2, this driver only version 3"),
        (
            lambda f: encode_reply(ReplyFrame(f.seq, ReplyKind.ERR, ("BUSY",))),
            "refused HELLO while busy with another host's command",
        ),
        (lambda f: hello_reply(f, quiet="0"), "limits out of range"),
    ],
)
def test_a_controller_without_protocol_3_is_refused_with_one_line(reply, match):
    port = ScriptedPort(lambda frame, count: [(0, reply(frame))])
    with pytest.raises(ProtocolMismatch, match=match) as caught:
        Controller(Link(port, SETTINGS)).hello()
    assert "\n" not in str(caught.value) and caught.value.exit_code == 3
