"""Reads are bounded: special files refused without blocking, sizes and JSON nesting capped.

Each case hung forever (a FIFO, /dev/urandom), crashed (/dev/zero, deeply nested JSON) or
gave a traceback before; each now ends in exit status 2 and one line, within a timeout.
"""

from __future__ import annotations

import json
import os
import stat

import pytest
from hypothesis import given
from hypothesis import strategies as st
from support.limits_helpers import one_line_error, run_capped

from chainfold.planner import limits
from chainfold.planner.errors import InputError
from chainfold.planner.files.plumbing import (
    json_depth,
    parse_json,
    read_bytes,
    read_json,
    write_texts,
)

DEEP = "[" * 100_000 + "]" * 100_000


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe.json"
    os.mkfifo(path)
    assert stat.S_ISFIFO(os.stat(path).st_mode)
    return path


@pytest.fixture
def deep(tmp_path):
    path = tmp_path / "d.json"
    path.write_text(DEEP)
    return path


def _special(name, fifo):
    return fifo if name == "fifo" else name


SPECIAL = ["fifo", "/dev/urandom", "/dev/zero"]


@pytest.mark.parametrize("special", SPECIAL)
@pytest.mark.parametrize(
    "args",
    [
        ["validate", "{f}"],
        ["analyze", "{f}"],
        ["plan-curve", "--edge", "10", "{f}"],
        ["analyze", "{plan}", "--profile", "{f}"],
        ["plan", "pyramid", "--transform", "{f}"],
        [
            "device",
            "--port",
            "chainfoldsim://?chains=1&particles=3",
            "--device-profile",
            "{f}",
            "status",
        ],
        ["plan", "{f}"],
    ],
    ids=["plan", "analyze", "curve", "profile", "transform", "device-profile", "model"],
)
def test_special_files_are_refused_without_blocking(tmp_path, fifo, special, args, small_plan):
    path = _special(special, fifo)
    argv = [a.format(f=path, plan=small_plan) for a in args]
    result = run_capped(argv, memory_gb=1.5, seconds=30)
    one_line_error(result, "not a regular file")


@pytest.mark.parametrize(
    "args",
    [
        ["validate", "{f}"],
        ["analyze", "{plan}", "--profile", "{f}"],
        ["plan", "pyramid", "--transform", "{f}"],
        [
            "device",
            "--port",
            "chainfoldsim://?chains=1&particles=3",
            "--device-profile",
            "{f}",
            "status",
        ],
    ],
    ids=["validate", "profile", "transform", "device-profile"],
)
def test_deeply_nested_json_gives_one_line(deep, small_plan, args):
    argv = [a.format(f=deep, plan=small_plan) for a in args]
    result = run_capped(argv, memory_gb=1.5, seconds=30)
    one_line_error(result, "d.json nests 100,000 levels", "JSON nesting depth")


@pytest.fixture(scope="module")
def small_plan(tmp_path_factory):
    path = tmp_path_factory.mktemp("plan") / "small.json"
    result = run_capped(
        ["plan", "pyramid", "--chains", "2", "--particles", "20", "-o", path], seconds=60
    )
    assert result.returncode == 0, result.stderr
    return path


def test_a_directory_is_named_as_a_directory(tmp_path):
    result = run_capped(["plan", tmp_path], seconds=30)
    one_line_error(result, "is a directory, not a model file")
    result = run_capped(["validate", tmp_path], seconds=30)
    one_line_error(result, "is a directory, not a plan file")


def test_a_file_over_the_text_limit_is_refused(tmp_path, monkeypatch):
    path = tmp_path / "big.json"
    path.write_text("[" + "0," * 1000 + "0]")
    monkeypatch.setenv("CHAINFOLD_MAX_TEXT_BYTES", "1000")
    with pytest.raises(InputError, match="over the 0.001 MB limit for a plan file"):
        read_json(path, "plan file")
    with pytest.raises(InputError, match="holds 2,003 bytes.*bytes per text file"):
        parse_json(path.read_bytes(), "upload")


def test_read_bytes_never_reads_past_its_limit(tmp_path):
    path = tmp_path / "f.bin"
    path.write_bytes(b"x" * 100)
    assert read_bytes(path, "file", 100) == b"x" * 100
    with pytest.raises(InputError, match="over the"):
        read_bytes(path, "file", 99)
    for never in (float("nan"), float("inf")):  # a limit is never switched off
        with pytest.raises(InputError, match="positive, finite number"):
            read_bytes(path, "file", never)


@pytest.mark.parametrize("value", ["inf", "Infinity", "nan", "0", "-1", "abc", "1e400"])
def test_a_limit_from_the_environment_is_positive_and_finite(monkeypatch, value):
    monkeypatch.setenv("CHAINFOLD_MAX_TEXT_BYTES", value)
    with pytest.raises(InputError, match="CHAINFOLD_MAX_TEXT_BYTES.*positive, finite number"):
        limits.TEXT_BYTES.value()


def test_the_depth_check_is_linear_on_escaped_quotes():
    """200 KB of escaped quotes kept the old regular expression busy for minutes."""
    import time

    from chainfold.planner.files.plumbing import json_depth

    for text in ('\\"' * 100_000, '["' + '\\"' * 100_000 + '"]', '"' + "\\\\" * 100_000):
        start = time.process_time()
        json_depth(text)
        assert time.process_time() - start < 0.5


def test_depth_counts_only_brackets_outside_strings():
    from chainfold.planner.files.plumbing import json_depth

    assert json_depth(r'["\\", ["[\"{"]]') == 2  # an escaped backslash, an escaped quote
    assert json_depth(r'["\\\"[[["]') == 1  # three backslashes: the quote is escaped
    assert json_depth("[" * 70 + "]" * 70) == 70


def test_a_key_given_twice_in_one_object_is_refused():
    with pytest.raises(InputError, match="key 'c' appears twice in one object"):
        parse_json('{"a": 1, "b": {"c": 2, "c": 3}}', "f.json")


@pytest.mark.parametrize(
    ("text", "depth"),
    [
        ("1", 0),
        ("[]", 1),
        ('{"a": [1, [2]]}', 3),
        ('["[[[[", "\\"[[["]', 1),  # brackets inside strings, escaped quotes, do not count
        ('{"k\\\\": [[]]}', 3),  # an escaped backslash ends the string
    ],
)
def test_json_depth_by_hand(text, depth):
    assert json_depth(text) == depth
    parse_json(text, "t")  # each is valid JSON


def test_the_depth_limit_is_checked_before_parsing(monkeypatch):
    assert parse_json("[[[1]]]", "t") == [[[1]]]
    monkeypatch.setenv(limits.JSON_DEPTH.env, "2")
    with pytest.raises(limits.LimitError, match="t nests 3 levels"):
        parse_json("[[[1]]]", "t")


def test_write_texts_writes_nothing_unless_every_output_can_be_written(tmp_path):
    good = tmp_path / "plan.json"
    with pytest.raises(InputError, match="cannot write"):
        write_texts([(good, "{}"), (tmp_path / "no" / "such" / "dir.svg", "<svg/>")])
    assert list(tmp_path.iterdir()) == []  # neither the output nor a temporary file
    write_texts([(good, "{}"), (tmp_path / "p.svg", "<svg/>")])
    assert good.read_text() == "{}" and (tmp_path / "p.svg").read_text() == "<svg/>"


def _depth_of(value) -> int:
    """Reference: the nesting depth of a parsed JSON value."""
    if isinstance(value, list):
        return 1 + max((_depth_of(v) for v in value), default=0)
    if isinstance(value, dict):
        return 1 + max((_depth_of(v) for v in value.values()), default=0)
    return 0


_json_values = st.recursive(
    st.none() | st.integers() | st.text(alphabet='[]{}"\\ab,:'),
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.text(alphabet='[]{}"\\k'), inner, max_size=3)
    ),
    max_leaves=20,
)


@given(_json_values)
def test_json_depth_matches_the_parsed_value(value):
    text = json.dumps(value)
    assert json_depth(text) == _depth_of(value)
    assert json_depth(text.encode()) == _depth_of(value)
