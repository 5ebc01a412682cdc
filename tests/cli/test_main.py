"""crlb.cli._main: the parser built from the command table, exit statuses, ``python -m crlb``."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import crlb
from crlb.cli import build_parser, main
from crlb.cli._commands import COMMANDS

from . import run


def test_help_and_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    assert "bound" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["--version"])
    assert "crlb" in capsys.readouterr().out
    assert main([]) == 2


def test_help_lists_every_command_of_the_table_in_order(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    where = [out.index(f"    {c.name}") for c in COMMANDS]
    assert where == sorted(where)


def test_unknown_command_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["gg"])
    assert exc.value.code == 2 and "invalid choice: 'gg'" in capsys.readouterr().err


def test_a_library_error_is_one_line_on_stderr_with_status_1(capsys):
    code, out, err = run(capsys, "g", "--alpha", "1.5")
    assert code == 1 and out == ""
    assert err.startswith("crlb g: error: ") and err.count("\n") == 1


def test_build_parser_declares_the_arguments_of_the_commands_asked_for():
    full = build_parser()
    assert full.parse_args(["bound", "net.json", "--dense"]).sparse is False
    only_g = build_parser(commands=["g"])
    assert only_g.parse_args(["g", "--alpha", "0.1", "0.2"]).alpha == [0.1, 0.2]
    with pytest.raises(SystemExit):  # bound is listed but takes no arguments here
        only_g.parse_args(["bound", "net.json"])


def _python(*args: str) -> subprocess.CompletedProcess:
    """A fresh interpreter that imports this crlb (the checkout, not an installed copy)."""
    root = str(Path(crlb.__file__).resolve().parents[1])
    path = os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env = {**os.environ, "PYTHONPATH": path}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env)


def test_python_dash_m_crlb():
    done = _python("-m", "crlb", "g", "--alpha", "0.5", "--json")
    assert done.returncode == 0, done.stderr
    assert '"rows"' in done.stdout
    assert _python("-m", "crlb").returncode == 2


def test_a_command_loads_only_its_own_family():
    probe = (
        "import sys; from crlb.cli import main\n"
        "code = main(sys.argv[1:])\n"
        "print(code, sorted(m for m in sys.modules if m.startswith('crlb.cli.') "
        "or m == 'crlb.sweep'))"
    )
    done = _python("-c", probe, "--version")
    assert done.stdout.strip() == "crlb " + crlb.__version__
    done = _python("-c", probe, "g", "--alpha", "0.5")
    last = done.stdout.strip().splitlines()[-1]
    assert last == (
        "0 ['crlb.cli._commands', 'crlb.cli._common', 'crlb.cli._fit', 'crlb.cli._main', "
        "'crlb.cli._theory']"
    ), done.stderr
