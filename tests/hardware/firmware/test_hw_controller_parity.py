"""The firmware answers every command of docs/protocol.md as the Python virtual controller does.

The same sequence of frames, good and bad, goes raw onto the pty of each controller
(2 chains); each reply must have the same kind, error code and error text (values
that differ between controllers, such as the clock, left out), and an OK the same
positional field count, the same named fields and the same values of the fields both
must agree on (protocol version, buses, limits, bus and motor state). The sequence
walks the protocol's table: every command, each refusal in the protocol's order
(bad arguments, bus index, bus mode, missing reset), the power-on limit, protocol
3's one polarity (``P``; version 2's ``F`` and ``S`` refused), the keep-alive
``! ALIVE`` (no reply) and a HELLO that takes over from a running WAIT.
"""

from __future__ import annotations

import pytest
import serial
from support.firmware import firmware_elf
from support.hw_helpers import RawLink, virtual_chain

from chainfold.hardware.framing import KEEPALIVE, encode_command

#: Sent raw as ``! ALIVE``: the transcript holds whatever arrives in the next 0.3 s.
ALIVE = ("! ALIVE",)
#: ``WAIT 60000``, a HELLO once it runs: both replies in the order they arrive.
TAKEOVER = ("HELLO during WAIT",)

FRAMES = [
    ("HELLO",),
    ("NOPE",),
    ("STATUS",),
    ALIVE,
    ("OW_RESET", "9"),
    ("OW_RESET", "x"),
    ("OW_RESET", "0"),
    ("OW_RESET", "1"),
    ("OW_RESET", "0"),
    ("OW_WRITE", "0", "ZZ"),
    ("OW_WRITE", "0"),
    ("OW_WRITE", "0", "AB" * 33),
    ("OW_WRITE", "0", "CC44"),
    ("OW_READ", "0", "0"),
    ("OW_READ", "0", "33"),
    ("OW_READ", "0", "2"),
    ("OW_RESET", "0"),
    ("OW_WRITE", "0", "F0"),
    ("OW_TRIPLET", "0", "2"),
    ("OW_TRIPLET", "0", "1"),
    ("OW_TRIPLETS", "0", "65", "00"),
    ("OW_TRIPLETS", "0", "8", "ZZ"),
    ("OW_TRIPLETS", "0", "8", "00"),
    ("OW_ACCESS", "9", ":0"),
    ("OW_ACCESS", "0"),
    ("OW_ACCESS", "0", "ZZ:2"),
    ("OW_ACCESS", "0", "CC:9"),
    ("OW_ACCESS", "0", "CCF5:12"),
    ("OW_ACCESS", "0", "CC"),
    ("OW_ACCESS", "0", "00" * 17 + ":0"),
    ("OW_ACCESS", "0", ":0", "CCF5:2", "33:8", "CC5AFE01:2", "CCF5:2", "CC5AFF00:2"),
    ("BUS", "POWER", "PPP", "100"),
    ("BUS", "POWER", "PX", "100"),
    ("BUS", "POWER", "L-", "100"),  # protocol 1's sides
    ("BUS", "POWER", "F-", "100"),  # protocol 2's forward polarity
    ("BUS", "POWER", "-S", "100"),  # protocol 2's select polarity
    ("BUS", "POWER", "P-", "6000"),
    ("BUS", "POWER", "P-", "abc"),
    ("BUS", "SIDEWAYS"),
    ("BUS", "POWER", "P-", "300"),
    ("OW_ACCESS", "0", ":0"),  # refused on a powered bus, which the refusal switches off
    ("BUS", "POWER", "P-", "300"),
    ("OW_RESET", "0"),
    ("CURRENT",),
    ("STATUS",),
    ("BUS", "DATA"),
    ("OW_WRITE", "1", "CC"),
    ("OW_RESET", "1"),
    ("OW_WRITE", "1", "CC"),
    ("WAIT", "-1"),
    ("WAIT", "600001"),
    ("WAIT", "1.5"),
    ("BUS", "POWER", "PP", "3000"),
    ALIVE,
    ("STATUS",),
    TAKEOVER,
    ("STATUS",),
    ("MOTOR", "SPIN"),
    ("MOTOR", "FOLD", "1", "0.5", "5"),
    ("MOTOR", "FOLD", "x", "10", "5"),
    ("MOTOR", "RELEASE", "100"),
    ("ENCODER",),
    ("STOP",),
    ("CURRENT",),
]

#: Named fields whose values both controllers must report alike.
AGREED = {"v", "buses", "pmax", "quiet", "bus", "motor", "ext"}
#: Commands whose positional answers both must give alike (the bus's own bytes).
SAME_VALUES = {"OW_ACCESS"}
#: Named fields whose values differ by nature (clocks, encoder, timings).
VARYING = {"t", "enc", "on_ms"}
#: Named fields only the firmware sends: its version in HELLO (hosts ignore it).
FIRMWARE_ONLY = {"fw"}


def _shape(reply, values: bool = False) -> tuple:
    """What must agree in one reply: kind and code, error text, fields (see the top);
    ``values``: the positional fields themselves too."""
    fields = reply.fields
    if values and reply.kind.value == "OK":
        return ("OK", *fields)
    if reply.kind.value == "ERR":
        text = tuple(f.split("=")[0] + "=" if f.split("=")[0] in VARYING else f for f in fields)
        return ("ERR", *text)
    named = dict(f.split("=", 1) for f in fields if "=" in f)
    named = {k: v for k, v in named.items() if k not in FIRMWARE_ONLY}
    agreed = sorted((k, v) for k, v in named.items() if k in AGREED)
    positional = sum("=" not in f for f in fields)
    return (reply.kind.value, positional, sorted(named), agreed)


def _takeover(link: RawLink) -> list[tuple]:
    """A HELLO while WAIT runs: the WAIT's reply, then the HELLO's, as they arrive."""
    wait = link.send("WAIT", "60000")
    link.until(wait, kinds=("BUSY",))
    hello = link.send("HELLO")
    _, seen = link.until(hello)
    finals = [r for r in seen if r.seq in (wait, hello) and r.kind.value in ("OK", "ERR")]
    return [("WAIT" if r.seq == wait else "HELLO", *_shape(r)) for r in finals]


def transcript(tmp_path, *options: str) -> list[tuple]:
    """Each step's replies, shaped by ``_shape``; at real time, so that the running WAIT
    is still running when the new host's HELLO arrives."""
    out = []
    with (
        virtual_chain(tmp_path, "--chains", "2", "--particles", "2", "--speed", "1", *options) as (
            pty,
            _,
        ),
        serial.Serial(pty, 115200, timeout=0.02) as port,
    ):
        link = RawLink(port)
        link.wait_ready()
        for frame in FRAMES:
            if frame is ALIVE:
                link.raw(encode_command(KEEPALIVE))
                out.append((frame, [r and r.kind.value for r in link.replies(0.3)]))
            elif frame is TAKEOVER:
                out.append((frame, _takeover(link)))
            else:
                reply = link.command(*frame)
                out.append((frame, _shape(reply, values=frame[0] in SAME_VALUES)))
    return out


@pytest.fixture(scope="module")
def transcripts(tmp_path_factory) -> tuple[list, list]:
    elf = str(firmware_elf())
    tmp = tmp_path_factory.mktemp("parity")
    return transcript(tmp), transcript(tmp, "--firmware", elf)


def test_firmware_replies_as_the_python_controller(transcripts):
    python, firmware = transcripts
    for ours, theirs in zip(python, firmware, strict=True):
        assert theirs == ours
    # the walk met every refusal code the commands can give
    codes = {r[1][1] for r in python if isinstance(r[1], tuple) and r[1][0] == "ERR"}
    assert codes == {"BAD_COMMAND", "NO_BUS", "BUS_MODE", "NEED_RESET", "POWER_LIMIT"}


def test_both_speak_protocol_3_refuse_the_old_polarities_and_hand_over_to_a_new_host(
    transcripts,
):
    for steps in transcripts:
        replies: dict[tuple, list] = {}
        for frame, reply in steps:
            replies.setdefault(frame, []).append(reply)
        hello = dict(replies[("HELLO",)][0][3])
        assert hello["v"] == "3" and hello["quiet"] == "1000" and hello["pmax"] == "5000"
        assert hello["ext"] == "access"  # both offer OW_ACCESS
        accessed = replies[FRAMES[[f[0] for f in FRAMES].index("OW_ACCESS") + 7]][0]
        assert accessed[0] == "OK" and accessed[1:3] == ("1:", "1:0F0F")  # idle: latches 1
        assert replies[ALIVE] == [[], []]  # the keep-alive has no reply, idle or powered
        for old in ("F-", "-S"):
            assert replies[("BUS", "POWER", old, "100")][0][:2] == ("ERR", "BAD_COMMAND")
        (wait, hello_again) = replies[TAKEOVER][0]
        assert wait == ("WAIT", "ERR", "STOPPED", "taken", "over")
        assert hello_again[:2] == ("HELLO", "OK")
        powered, taken_over = replies[("STATUS",)][2:4]  # around the takeover
        assert dict(powered[3])["bus"] == "power"  # ! ALIVE left the power phase alone
        assert dict(taken_over[3])["bus"] == "data"  # the takeover ended it
