"""The command registry: ``chainfold COMMAND`` imports only its own command's module."""

from __future__ import annotations

import subprocess
import sys

from chainfold.app.cli import build_parser, command_modules


def _commands(parser) -> set[str]:
    action = next(a for a in parser._actions if a.dest == "command")
    return set(action.choices)


def test_every_command_is_found_by_its_name_alone():
    everything = _commands(build_parser())
    assert len(everything) == len(command_modules()) >= 7
    for command in everything:
        assert _commands(build_parser(command)) == {command}
    assert _commands(build_parser("no-such-command")) == everything


def test_chainfold_plan_does_not_import_the_hardware_driver(tmp_path):
    code = (
        "import sys\n"
        "from chainfold.app.cli import main\n"
        "main(['plan', 'pyramid', '--chains', '2', '-o', sys.argv[1]])\n"
        "print(sorted(m for m in sys.modules if m.startswith('chainfold.hardware')))\n"
    )
    out = tmp_path / "plan.json"
    done = subprocess.run(
        [sys.executable, "-c", code, str(out)], capture_output=True, text=True, check=True
    )
    assert out.is_file()
    assert done.stdout.strip() == "[]"
