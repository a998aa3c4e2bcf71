"""Typed calls of the controller's primitives, and a 1-Wire master over them."""

from __future__ import annotations

import contextlib
import functools
from dataclasses import dataclass

from chainfold.hardware.driver.link import Link
from chainfold.hardware.errors import (
    DeviceFault,
    DeviceTimeout,
    EmergencyStopped,
    LinkError,
    ProtocolMismatch,
)
from chainfold.hardware.framing import ReplyFrame
from chainfold.hardware.protocol import (
    ACCESS_EXTENSION,
    EXTENSIONS_FIELD,
    MAX_ACCESS_READ,
    MAX_ACCESSES,
    MAX_FRAME,
    PROTOCOL_VERSION,
    BusMode,
    Command,
    ErrorCode,
    MotorMode,
    Polarity,
)

__all__ = ["DeviceInfo", "DeviceStatus", "Controller", "LinkMaster"]

_OW_CHUNK = 32  # bytes per OW_WRITE frame, well inside MAX_FRAME
_MAX_TRIPLETS = 64  # triplets per OW_TRIPLETS frame on a clean line (the protocol's limit)
_MIN_TRIPLETS = 4  # ... and the fewest on a noisy one
assert 40 + 2 * _OW_CHUNK < MAX_FRAME
assert MAX_ACCESS_READ <= _OW_CHUNK


#: The host-silence limit a controller that does not announce ``quiet=`` is taken to have.
DEFAULT_QUIET_MS = 1000.0


@dataclass(frozen=True)
class DeviceInfo:
    """What the handshake tells: name, protocol version, buses, power-on limit, and the
    host silence (ms) after which the controller cuts power and stops the motor."""

    name: str
    protocol: int
    buses: int
    max_power_ms: float
    quiet_ms: float = DEFAULT_QUIET_MS
    extensions: frozenset[str] = frozenset()

    @property
    def offers_access(self) -> bool:
        """The controller runs several 1-Wire transactions per frame (``OW_ACCESS``)."""
        return ACCESS_EXTENSION in self.extensions


@dataclass(frozen=True)
class DeviceStatus:
    time_ms: float
    bus: BusMode
    motor: MotorMode
    encoder: int


class Controller:
    """The controller's primitives as methods (docs/protocol.md)."""

    def __init__(self, link: Link) -> None:
        self.link = link
        self.last_time_ms: float | None = None  # the device clock at the last STATUS

    def hello(self) -> DeviceInfo:
        """The capability/version handshake; raises ProtocolMismatch for a foreign device.

        HELLO also takes the device over: a command a lost host left running is ended by
        the device first (its reply carries the old number, which the link ignores), so a
        new host can read the state and unfold at once (docs/protocol.md "Host loss and takeover").
        """
        self.link.flush_input()
        try:
            reply = self._hello_reply()
        except EmergencyStopped:
            # our HELLO drew the number of the command it ended: that command's
            # "taken over" reply came under our number; ask again (a new number)
            reply = self._hello_reply()
        fields = reply.field_map()
        try:
            info = DeviceInfo(
                name=fields["id"],
                protocol=int(fields["v"]),
                buses=int(fields["buses"]),
                max_power_ms=float(fields["pmax"]),
                quiet_ms=float(fields.get("quiet", DEFAULT_QUIET_MS)),
                extensions=frozenset(filter(None, fields.get(EXTENSIONS_FIELD, "").split(","))),
            )
        except (KeyError, ValueError):
            raise ProtocolMismatch(
                f"{self.link.name} answered HELLO without id, v, buses and pmax"
            ) from None
        if not info.name.startswith("chainfold"):
            raise ProtocolMismatch(
                f"{self.link.name} is a {info.name!r}, not a chainfold controller"
            )
        if info.protocol != PROTOCOL_VERSION:
            raise ProtocolMismatch(
                f"{self.link.name} speaks protocol version {info.protocol}, this driver "
                f"only version {PROTOCOL_VERSION} (one bus polarity, host keep-alive and "
                "takeover): update the controller's firmware"
            )
        if info.buses < 1:
            raise ProtocolMismatch(f"{self.link.name} reports no 1-Wire bus")
        if not 0 < info.quiet_ms < float("inf") or not 0 < info.max_power_ms < float("inf"):
            raise ProtocolMismatch(f"{self.link.name} announced limits out of range: {fields}")
        # keep-alives at least twice per quiet limit, whatever the settings say
        self.link.keepalive_s = min(self.link.settings.keepalive_s, info.quiet_ms / 2000.0)
        return info

    def _hello_reply(self) -> ReplyFrame:
        settings = self.link.settings
        try:
            return self.link.command(
                Command.HELLO,
                timeout_s=settings.handshake_timeout_s,
                retries=settings.handshake_retries,
            )
        except LinkError:
            raise ProtocolMismatch(
                f"{self.link.name} answers, but not with an intact chainfold HELLO reply "
                "(another kind of device, or a very noisy line)"
            ) from None
        except EmergencyStopped:
            raise
        except DeviceFault as fault:
            if fault.code == ErrorCode.BUSY.value:
                raise ProtocolMismatch(
                    f"{self.link.name} refused HELLO while busy with another host's command: "
                    f"it does not let a new host take over (older than protocol "
                    f"{PROTOCOL_VERSION}); power-cycle it or update its firmware"
                ) from None
            raise

    def status(self) -> DeviceStatus:
        fields = self.link.command(Command.STATUS).field_map()
        try:
            status = DeviceStatus(
                float(fields["t"]),
                BusMode(fields["bus"]),
                MotorMode(fields["motor"]),
                int(fields["enc"]),
            )
        except (KeyError, ValueError):
            raise DeviceFault(f"unreadable STATUS reply {fields}") from None
        self.last_time_ms = status.time_ms
        return status

    def time_ms(self) -> float:
        return self.status().time_ms

    def bus_power(self, polarities: list[Polarity], max_ms: float) -> None:
        self.link.command(
            Command.BUS, "POWER", "".join(p.value for p in polarities), f"{max_ms:.0f}"
        )

    def bus_data(self) -> None:
        self.link.command(Command.BUS, "DATA")

    def current_ma(self) -> list[float]:
        return [float(v) for v in self.link.command(Command.CURRENT).fields]

    def wait(self, ms: float) -> None:
        self.link.command(Command.WAIT, f"{ms:.0f}", device_ms=ms)

    def motor_fold(self, target: int, timeout_ms: float, duty: float) -> ReplyFrame:
        return self.link.command(
            Command.MOTOR,
            "FOLD",
            int(target),
            f"{timeout_ms:.0f}",
            f"{duty:.3f}",
            device_ms=timeout_ms,
        )

    def motor_release(self, timeout_ms: float) -> ReplyFrame:
        return self.link.command(
            Command.MOTOR, "RELEASE", f"{timeout_ms:.0f}", device_ms=timeout_ms
        )

    def encoder(self) -> int:
        return int(self.link.command(Command.ENCODER).fields[0])

    def stop(self) -> None:
        self.link.command(Command.STOP)

    def safe_off(self) -> None:
        """Motor and power off, whatever state the link is in: STOP, else an emergency stop."""
        try:
            if self.link.lost:
                raise DeviceTimeout("link lost")
            self.link.command(Command.STOP, retries=3)
        except Exception:  # noqa: BLE001 - best effort on the way out of an error
            with contextlib.suppress(Exception):
                self.link.emergency_stop()


@functools.lru_cache(maxsize=1 << 16)
def _access_token(data: bytes, count: int) -> str:
    """One OW_ACCESS argument: the bytes to write as hex, a colon, the bytes to read."""
    return f"{data.hex().upper()}:{count}"


class LinkMaster:
    """A ``onewire.OneWireMaster`` for bus ``index`` of a controller; with ``access`` (the
    controller announced the extension) it also offers ``access``: OW_ACCESS frames."""

    def __init__(self, link: Link, index: int, access: bool = False) -> None:
        self.link = link
        self.index = index
        self._batch = _MAX_TRIPLETS  # triplets per OW_TRIPLETS frame, adapted to the line
        if not access:
            self.access = None  # onewire's functions then compose reset, write and read

    def access(self, accesses: list[tuple[bytes, int]]) -> list[tuple[bool, bytes]]:
        """Each (bytes, count): a reset pulse, the bytes written, ``count`` bytes read; the
        presence and the bytes read of each, in as few OW_ACCESS frames as fit (fewer
        per frame while frames need resends, as ``triplets``)."""
        most = MAX_ACCESSES
        loss = self.link.frame_loss
        if loss > 0:
            most = max(1, int(MAX_ACCESSES * (1 - loss) ** 4))
        out: list[tuple[bool, bytes]] = []
        frame: list[str] = []
        room = MAX_FRAME - len(f"9999 {Command.OW_ACCESS.value} {self.index}") - len("*CCCC")
        for data, count in accesses:
            token = _access_token(data, count)
            if frame and (len(frame) == most or room < len(token) + 1):
                out += self._access_frame(frame)
                frame = []
                room = MAX_FRAME - len(f"9999 {Command.OW_ACCESS.value} {self.index}") - 5
            frame.append(token)
            room -= len(token) + 1
        if frame:
            out += self._access_frame(frame)
        return out

    def _access_frame(self, tokens: list[str]) -> list[tuple[bool, bytes]]:
        fields = self.link.command(Command.OW_ACCESS, self.index, *tokens).fields
        if len(fields) != len(tokens):
            raise DeviceFault(f"unreadable OW_ACCESS reply {fields}")
        out = []
        for field, token in zip(fields, tokens, strict=True):
            presence, colon, text = field.partition(":")
            try:
                data = bytes.fromhex(text)
            except ValueError:
                data = None
            count = int(token.rpartition(":")[2])
            if not colon or presence not in ("0", "1") or data is None or len(data) != count:
                raise DeviceFault(f"unreadable OW_ACCESS reply {fields}")
            out.append((presence == "1", data))
        return out

    def reset(self) -> bool:
        return self.link.command(Command.OW_RESET, self.index).fields[0] == "1"

    def write(self, data: bytes) -> None:
        for start in range(0, len(data), _OW_CHUNK):
            self.link.command(
                Command.OW_WRITE, self.index, data[start : start + _OW_CHUNK].hex().upper()
            )

    def read(self, count: int) -> bytes:
        out = b""
        while len(out) < count:
            size = min(_OW_CHUNK, count - len(out))
            out += bytes.fromhex(self.link.command(Command.OW_READ, self.index, size).fields[0])
        return out

    def triplet(self, direction: int) -> tuple[int, int, int]:
        fields = self.link.command(Command.OW_TRIPLET, self.index, direction).fields
        id_bit, cmp_bit, taken = (int(f) for f in fields[:3])
        return id_bit, cmp_bit, taken

    def triplets(self, directions: list[int]) -> list[tuple[int, int, int]]:
        """Triplets in as few OW_TRIPLETS frames as the line allows, each with its direction.

        A frame holds up to 64 triplets; while frames need resends (a noisy line) the
        batch halves, down to 4 per frame, and it doubles again after clean frames, so a
        few percent of corrupt bytes slow the search down instead of stopping it.
        """
        out: list[tuple[int, int, int]] = []
        start = 0
        loss = self.link.frame_loss  # short frames need resends too: long ones are worse
        if loss > 0:
            self._batch = min(self._batch, max(_MIN_TRIPLETS, int(_MAX_TRIPLETS * (1 - loss) ** 4)))
        while start < len(directions):
            chunk = directions[start : start + self._batch]
            before = self.link.resends
            out += self._triplet_frame(chunk)
            start += len(chunk)
            if self.link.resends > before:
                self._batch = max(_MIN_TRIPLETS, self._batch // 2)
            else:
                self._batch = min(_MAX_TRIPLETS, self._batch * 2)
        return out

    def _triplet_frame(self, directions: list[int]) -> list[tuple[int, int, int]]:
        size = (len(directions) + 7) // 8
        packed = sum((d & 1) << i for i, d in enumerate(directions)).to_bytes(size, "little")
        fields = self.link.command(
            Command.OW_TRIPLETS, self.index, len(directions), packed.hex().upper()
        ).fields
        try:
            columns = [int.from_bytes(bytes.fromhex(f), "little") for f in fields[:3]]
        except ValueError:
            raise DeviceFault(f"unreadable OW_TRIPLETS reply {fields}") from None
        if len(columns) != 3:
            raise DeviceFault(f"unreadable OW_TRIPLETS reply {fields}")
        return [tuple(c >> i & 1 for c in columns) for i in range(len(directions))]
