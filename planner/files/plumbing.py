"""File plumbing shared by every reader and writer (docs/limits.md "Files").

Reads open regular files only (a FIFO, a device such as /dev/zero or a directory is refused
before it is opened, so a read never blocks) and read at most a byte limit; JSON is checked
for its nesting depth before it is parsed. Writes are atomic (a temporary file in the same
folder, then a rename), and ``write_texts`` writes several outputs only when all of them
can be written. Every problem is an InputError of one line naming the file.
"""

from __future__ import annotations

import json
import math
import os
import stat
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from chainfold.planner import limits
from chainfold.planner.errors import InputError

__all__ = [
    "check_archive",
    "parse_json",
    "read_bytes",
    "read_json",
    "read_json_as",
    "read_text",
    "RewrittenFile",
    "write_output",
    "write_outputs",
    "write_text",
    "write_texts",
]


def read_bytes(path, what: str, max_bytes: float | None = None) -> bytes:
    """The content of the regular file ``path``, at most ``max_bytes`` long.

    ``max_bytes`` None means the text-file limit (limits.TEXT_BYTES); it must be a
    positive number (NaN is refused, so a limit is never switched off by accident).
    """
    limit = limits.TEXT_BYTES.value() if max_bytes is None else max_bytes
    limit = positive_limit(limit, f"the size limit for a {what}")
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{path}: no such {what}") from None
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: cannot read {what}: {_reason(error)}") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{path}: is a directory, not a {what}")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{path}: not a regular file (a pipe or a device), not a {what}")
    if info.st_size > limit:
        raise InputError(_too_big(path, info.st_size, limit, what))
    try:
        with open(path, "rb") as handle:
            read_at_most = int(min(limit, 2**62)) + 1
            data = handle.read(read_at_most)  # a file growing since stat is cut off here
    except OSError as error:
        raise InputError(f"{path}: cannot read {what}: {error.strerror or error}") from None
    if len(data) > limit:
        raise InputError(_too_big(path, len(data), limit, what))
    return data


def _reason(error: BaseException) -> str:
    return getattr(error, "strerror", None) or " ".join(str(error).split())


def _too_big(path, size: float, limit: float, what: str) -> str:
    return f"{path}: {size / 1e6:.1f} MB is over the {limit / 1e6:g} MB limit for a {what}"


def read_text(path, what: str) -> str:
    """The text (UTF-8) of ``path``; InputError names the file and says what is wrong."""
    return decode_text(read_bytes(path, what), str(path))


def decode_text(data: bytes, where: str) -> str:
    """UTF-8 text (a byte-order mark allowed) of ``data``, or InputError."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{where}: not a text file") from None


# Every byte but the backslash, the quote and the four brackets, deleted before counting.
_NOT_STRUCTURE = bytes(sorted(set(range(256)) - set(b'\\"[]{}')))


def json_depth(text: str | bytes) -> int:
    r"""How deeply the arrays and objects of JSON ``text`` nest (0 for a bare value).

    Brackets inside strings do not count (``json_objects``, which does the work).

    >>> json_depth(r'{"a": [1, {"b": "[[\"]"}], "c": "\\"}')
    3
    >>> json_depth('"not [ counted"'), json_depth('[[[]]]'), json_depth('7')
    (0, 3, 0)
    """
    return len(json_objects(text)) - 1


def json_objects(text: str | bytes) -> np.ndarray:
    r"""(D + 1,) int: how many objects (``{``) open at each depth 1..D of JSON ``text`` as
    elements of an array (the top-level object counts at depth 1), D its nesting depth
    (entry 0 is always 0). Read before parsing: a plan file's chains are the objects in an
    array at depth 3, its particles those at depth 5 (docs/plan-file.md), so a file of too
    many can be refused before it is parsed; an object that is a key's value (a plan's
    ``relief.model_mm``) is no element and does not count.

    One linear pass in numpy (a radix sort of the brackets by depth included): a quote is
    escaped when an odd run of backslashes stands right before it; the unescaped quotes open
    and close the strings, and brackets inside strings do not count. (Outside strings a
    backslash is not JSON; the parser refuses it afterwards.) About 0.15 s for a 9 MB plan
    file, and linear for any input, escaped quotes included.

    >>> json_objects('{"chains": [{"particles": [{}, {}]}, {"x": "{{"}]}').tolist()
    [0, 1, 0, 2, 0, 2]
    >>> json_objects('{"relief": {"model_mm": {}}, "chains": [{}]}').tolist()
    [0, 1, 0, 1]
    >>> json_objects('7').tolist()
    [0]
    """
    data = text.encode("utf-8", errors="replace") if isinstance(text, str) else bytes(text)
    marks = np.frombuffer(data.translate(None, _NOT_STRUCTURE), dtype=np.uint8)
    backslash = marks == ord("\\")
    index = np.arange(len(marks))
    # the start of the run of backslashes that ends right before each mark
    last_other = np.maximum.accumulate(np.where(backslash, -1, index))
    run_before = np.zeros(len(marks), dtype=np.int64)
    run_before[1:] = np.where(backslash[:-1], index[:-1] - last_other[:-1], 0)
    quote = (marks == ord('"')) & (run_before % 2 == 0)
    outside = np.cumsum(quote) % 2 == 0  # after an even number of quotes: not in a string
    braces = (marks == ord("{")) & outside
    opening = braces | ((marks == ord("[")) & outside)
    step = np.zeros(len(marks), dtype=np.int32)
    step[opening] = 1
    step[((marks == ord("]")) | (marks == ord("}"))) & outside] = -1
    depth = np.cumsum(step)
    deepest = int(depth.max(initial=0))
    # each bracket's container: the last bracket opened one level up before it (any later
    # one at that level would have had to close it first), found by one sorted search
    where = np.flatnonzero(opening)
    level = depth[where]
    if deepest >= 2**15:  # far past any depth limit: every object counts (parse_json refuses)
        return np.bincount(depth[braces], minlength=deepest + 1)[: deepest + 1]
    order = np.argsort(level.astype(np.int16), kind="stable")  # by level, then position
    key = level[order].astype(np.int64) * (len(marks) + 1) + where[order]
    query = (level.astype(np.int64) - 1) * (len(marks) + 1) + where
    container = order[np.maximum(np.searchsorted(key, query) - 1, 0)]
    parent_is_array = marks[where[container]] == ord("[")
    in_array = (level == 1) | ((level[container] == level - 1) & parent_is_array)
    counted = braces[where] & in_array
    return np.bincount(level[counted], minlength=deepest + 1)[: deepest + 1]


def parse_json(text: str | bytes, where: str, objects=None):
    """The JSON value of ``text``; refused past the nesting limit (limits.JSON_DEPTH) and
    when an object names a key twice. ``objects``, if given, is called with
    ``json_objects(text)`` before the text is parsed (a size check of the caller's)."""
    if isinstance(text, bytes | bytearray):
        limits.TEXT_BYTES.check(len(text), where, verb="holds")
        text = decode_text(bytes(text), where)
    counts = json_objects(text)
    limits.JSON_DEPTH.check(len(counts) - 1, where, verb="nests")
    if objects is not None:
        try:
            objects(counts)
        except InputError as error:
            raise type(error)(f"{where}: {error}") from None
    try:
        return json.loads(text, object_pairs_hook=_unique_keys(where))
    except _DuplicateKey as error:
        raise InputError(str(error)) from None
    except json.JSONDecodeError as error:
        raise InputError(f"{where}: not valid JSON (line {error.lineno}: {error.msg})") from None
    except RecursionError:  # only with a JSON_DEPTH raised past Python's own recursion limit
        raise InputError(f"{where}: JSON nested too deeply for this Python") from None
    except ValueError as error:  # a number too long to convert
        raise InputError(f"{where}: not valid JSON ({error})") from None


class _DuplicateKey(Exception):
    """Raised from inside json.loads, so that its ValueError handlers do not reword it."""


def _unique_keys(where: str):
    """json's object hook that refuses a key given twice in one object: JSON parsers
    disagree on which one wins (Python's takes the last), so such a file has no meaning."""

    def build(pairs: list[tuple[str, object]]) -> dict:
        value = dict(pairs)
        if len(value) != len(pairs):
            seen: set[str] = set()
            twice = next(k for k, _ in pairs if k in seen or seen.add(k))
            raise _DuplicateKey(
                f"{where}: not valid JSON (key {twice!r} appears twice in one object)"
            )
        return value

    return build


def read_json(path, what: str, objects=None):
    """The JSON value in ``path``; InputError names the file and the first problem
    (``objects``: as in ``parse_json``)."""
    return parse_json(read_text(path, what), str(path), objects)


def read_json_as(path, what: str, parse):
    """``parse(value)`` of the JSON in ``path``; its InputError (or TypeError) is prefixed
    with the file's name, so every problem is one line naming the file."""
    data = read_json(path, what)
    try:
        return parse(data)
    except (InputError, TypeError) as error:
        raise InputError(f"{path}: {error}") from None


def check_archive(data: bytes, where: str) -> None:
    """Refuse a zip archive (a 3MF model) that unpacks past limits.UNPACKED_BYTES.

    Data that is no zip archive passes: the format's reader refuses it in its own words.

    The sizes come from the archive's directory (zipfile.infolist), before anything is
    unpacked; the reader that unpacks it later stops at the sizes the directory states.
    """
    import io

    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            total = sum(info.file_size for info in archive.infolist())
    except (zipfile.BadZipFile, OSError, ValueError, EOFError):
        return  # not an archive at all: the format's reader says so in its own words
    limits.UNPACKED_BYTES.check(total, where, verb="unpacks to")


def write_text(path, text: str) -> None:
    """Write a text file atomically, so a reader never sees half a file; InputError if it
    cannot be written."""
    write_texts([(path, text)])


def write_texts(outputs) -> None:
    """Write every (path, text) of ``outputs``: ``write_outputs`` for text."""
    write_outputs(outputs)


def write_outputs(outputs) -> None:
    """Write every (path, text or bytes) of ``outputs``, and none unless all can be, the
    way Unix tools write (docs/limits.md "Files"):

    - a regular file (new or existing) is replaced atomically: the text goes to a temporary
      file beside it, renamed into place only when every output is complete, so a failed
      run leaves an existing file as it was; an existing file keeps its permissions, a new
      one gets 0666 less the umask;
    - a symbolic link is followed: its target is replaced that way, the link stays;
    - a FIFO or a device (``-o /dev/stdout``, a named pipe) is written in place, after
      every regular output has been staged.
    """
    staged: list[tuple[str, Path]] = []
    in_place: list[tuple[Path, str]] = []
    try:
        for path, text in outputs:
            target = _write_target(Path(path))
            if target.exists() and not target.is_file():
                in_place.append((target, text))
                continue
            try:
                fd, tmp = tempfile.mkstemp(
                    dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
                )
                staged.append((tmp, target))
                os.fchmod(fd, _new_mode(target))
                with _opened(fd, text) as handle:
                    handle.write(text)
            except OSError as error:
                raise InputError(f"{path}: cannot write: {error.strerror or error}") from None
        for target, text in in_place:
            try:
                with _opened(target, text) as handle:
                    handle.write(text)
            except OSError as error:
                raise InputError(f"{target}: cannot write: {error.strerror or error}") from None
        for tmp, target in staged:
            try:
                os.replace(tmp, target)
            except OSError as error:
                raise InputError(f"{target}: cannot write: {error.strerror or error}") from None
    finally:
        for tmp, _ in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)


def _opened(file, content):
    """``file`` (a path or a descriptor) opened to write ``content``, text or bytes."""
    if isinstance(content, bytes | bytearray | memoryview):
        return open(file, "wb")
    return open(file, "w", encoding="utf-8")


def _write_target(path: Path) -> Path:
    """What writing ``path`` replaces: the file a chain of symbolic links ends at (a
    dangling link: the file it names, created); a directory is refused."""
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    if target.is_dir():
        raise InputError(f"{path}: is a directory")
    return target


def _new_mode(target: Path) -> int:
    """The permissions of the file that replaces ``target``: its own when it exists, else
    0666 less the process's umask (as open(2) gives a new file)."""
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        return 0o666 & ~_umask()


def _umask() -> int:
    """The process's umask, read without changing it (os.umask would set it, which is not
    safe while other threads create files)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    return 0o022


class RewrittenFile:
    """One text file replaced whole again and again (a simulator's state file, after every
    command), by ``write_outputs``'s rules: a symbolic link is followed and its target
    replaced, an existing file keeps its permissions (a new one gets 0666 less the umask),
    a FIFO or a device is written in place. The target and its permissions are looked up
    once, and each ``write`` is one open, one write and one rename of a temporary name of
    this object's own: about half of ``write_text``'s time (0.3 ms against 0.64 ms for a
    160-particle state on an ext4 disk)."""

    def __init__(self, path) -> None:
        self.path = Path(path)
        self._target = Path(os.path.realpath(self.path)) if self.path.is_symlink() else self.path
        self._in_place = self._target.exists() and not self._target.is_file()
        self._mode = _new_mode(self._target)
        self._tmp = self._target.with_name(f".{self._target.name}.{os.getpid()}.{id(self)}.tmp")

    def write(self, text: str) -> None:
        """Replace the file's content by ``text``; InputError of one line if it cannot be."""
        try:
            if self._in_place:
                with open(self._target, "w", encoding="utf-8") as handle:
                    handle.write(text)
                return
            with open(self._tmp, "w", encoding="utf-8") as handle:
                os.fchmod(handle.fileno(), self._mode)
                handle.write(text)
            os.replace(self._tmp, self._target)
        except OSError as error:
            self._tmp.unlink(missing_ok=True)
            raise InputError(f"{self.path}: cannot write: {error.strerror or error}") from None


def write_output(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically, or to stdout when path is None or '-'."""
    if path is None or str(path) == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        write_text(path, text)


def positive_limit(value, what: str) -> float:
    """``value`` as a size limit: a positive, finite number (NaN and infinity are refused:
    a limit is never switched off, docs/limits.md)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (number > 0 and math.isfinite(number)):
        raise InputError(f"{what} must be a positive, finite number, got {value!r}")
    return number
