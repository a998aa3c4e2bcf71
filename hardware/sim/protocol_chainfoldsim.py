"""pyserial URL handler ``chainfoldsim://``: the virtual chain inside this process.

``serial.serial_for_url("chainfoldsim://?chains=2&particles=6&seed=1&speed=max")``
returns a serial-port-like object whose other end is a VirtualController, the way
pyserial's own ``loop://`` works. At a finite speed the controller runs in its own
thread and paces itself against the clock. At ``speed=max`` no command waits for
real time, so the controller runs in the writing thread instead: each write runs
the commands it completes before returning, which spares every command two
thread hand-overs (a large display's localization sends ~10^5 commands). A write
from another thread while a command runs (an emergency stop) is only queued; the
running command sees it when it polls its input, as on the real device. A host
inside its write cannot fall silent, so the inline controller does not count host
silence; the threaded one does (the host sends ``! ALIVE`` while it waits).

The inline controller on a clean line (no ``corrupt`` or ``drop`` fault, no ``direct=0``)
also offers
``execute``: the host's link hands it each command as a frame object and gets the reply
back in the same call, without encoding, checksums or byte queues (``Link`` uses it
when the port offers it; every other port, and a noisy virtual line, goes through
bytes). The commands, their order, the device's clock and state are the same.
Importing ``chainfold.hardware`` registers the scheme
(``serial.protocol_handler_packages``). Options: see ``sim_config.config_from_url``.
"""

from __future__ import annotations

import math
import queue
import threading
import time

from serial.serialutil import PortNotOpenError, SerialBase, SerialException

from chainfold.hardware.sim.config import config_from_url
from chainfold.hardware.sim.device import VirtualController
from chainfold.hardware.sim.ports import QueuePort
from chainfold.hardware.sim.state import StateFileWriter
from chainfold.planner.errors import InputError

__all__ = ["Serial"]


class Serial(SerialBase):
    """A serial port whose far end is the virtual chain."""

    def __init__(self, *args, **kwargs) -> None:
        self.controller: VirtualController | None = None
        self._to_device: queue.Queue | None = None
        self._to_host: queue.Queue | None = None
        self._buffer = bytearray()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._inline = False  # run the controller in the writing thread (speed=max)
        self.execute = None  # the direct path, offered once open (see the module docstring)
        self._runner = threading.Lock()
        super().__init__(*args, **kwargs)

    def open(self) -> None:
        if self.is_open:
            raise SerialException("Port is already open.")
        if self._port is None:
            raise SerialException("Port must be configured before it can be used.")
        try:
            config, state_path = config_from_url(self._port)
        except InputError as error:
            raise SerialException(str(error)) from None
        self._to_device, self._to_host = queue.Queue(), queue.Queue()
        writer = StateFileWriter(state_path) if state_path else None
        self.controller = VirtualController(
            config, QueuePort(self._to_device, self._to_host), on_change=writer
        )
        self._stop.clear()
        self._inline = math.isinf(config.speed)
        clean = config.faults.corrupt_rate == 0 and config.faults.drop_rate == 0
        self.execute = self._execute if self._inline and clean and config.direct else None
        if self._inline:
            self.controller.step(0)  # publishes nothing yet; the first write serves
        else:
            self._thread = threading.Thread(
                target=self.controller.serve,
                args=(self._stop.is_set,),
                daemon=True,
                name="chainfold-virtual-chain",
            )
            self._thread.start()
        self.is_open = True

    def close(self) -> None:
        if self.is_open:
            self.is_open = False
            self._stop.set()
            if self._thread is not None:
                self._thread.join(timeout=5)
            elif self.controller is not None:
                with self._runner:
                    self.controller.shut_down()
        super().close()

    def _reconfigure_port(self, *args, **kwargs) -> None:
        """Baud rate and framing mean nothing here."""

    def _drain(self, timeout: float | None) -> None:
        try:
            if timeout is None:
                self._buffer += self._to_host.get()
            elif timeout > 0:
                self._buffer += self._to_host.get(timeout=timeout)
            while True:
                self._buffer += self._to_host.get_nowait()
        except queue.Empty:
            pass

    @property
    def in_waiting(self) -> int:
        if not self.is_open:
            raise PortNotOpenError()
        self._drain(0)
        return len(self._buffer)

    def read(self, size: int = 1) -> bytes:
        if not self.is_open:
            raise PortNotOpenError()
        deadline = None if self._timeout is None else time.monotonic() + self._timeout
        self._drain(0)
        while len(self._buffer) < size:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                break
            self._drain(left)
        data = bytes(self._buffer[:size])
        del self._buffer[:size]
        return data

    def write(self, data) -> int:
        if not self.is_open:
            raise PortNotOpenError()
        data = bytes(data)
        self._to_device.put(data)
        if self._inline:
            self._serve_inline()
        return len(data)

    def _execute(self, frame):
        """One command as a frame object, its reply back (VirtualController.execute)."""
        if not self.is_open:
            raise PortNotOpenError()
        with self._runner:
            return self.controller.execute(frame)

    def _serve_inline(self) -> None:
        """Run every command that has arrived, unless another thread is running one."""
        while not self._to_device.empty():
            if not self._runner.acquire(blocking=False):
                return  # the running command will poll what was just queued
            try:
                self.controller.step(0, self._stop.is_set, host_waiting=True)
            finally:
                self._runner.release()

    def reset_input_buffer(self) -> None:
        if not self.is_open:
            raise PortNotOpenError()
        self._drain(0)
        self._buffer.clear()

    def reset_output_buffer(self) -> None:
        """Writes are handed over at once; nothing waits."""

    def _update_break_state(self) -> None: ...

    def _update_rts_state(self) -> None: ...

    def _update_dtr_state(self) -> None: ...

    @property
    def cts(self) -> bool:
        return True

    @property
    def dsr(self) -> bool:
        return True

    @property
    def ri(self) -> bool:
        return False

    @property
    def cd(self) -> bool:
        return True
