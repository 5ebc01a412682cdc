"""crlb.cli._commands: the command table, checked entry by entry."""

import ast
import importlib
import inspect
from pathlib import Path

import pytest

import crlb.cli
from crlb.cli import main
from crlb.cli._commands import BY_NAME, COMMANDS

CLI_DIR = Path(crlb.cli.__file__).parent
FAMILIES = sorted({c.family for c in COMMANDS})


def test_names_are_unique_and_by_name_indexes_them():
    assert len(BY_NAME) == len(COMMANDS)
    assert all(BY_NAME[c.name] is c for c in COMMANDS)


@pytest.mark.parametrize("cmd", COMMANDS, ids=lambda c: c.name)
def test_every_entry_resolves_to_an_add_and_a_run_function(cmd):
    add, run = cmd.functions()
    assert add.__module__ == run.__module__ == f"crlb.cli.{cmd.family}"
    assert list(inspect.signature(add).parameters) == ["p"]
    assert list(inspect.signature(run).parameters) == ["args"]
    assert cmd.help and "\n" not in cmd.help


@pytest.mark.parametrize("family", FAMILIES)
def test_every_command_function_of_a_family_is_in_the_table(family):
    module = importlib.import_module(f"crlb.cli.{family}")
    listed = {name for c in COMMANDS if c.family == family for name in (c.add, c.run)}
    public = {n for n in module.__all__ if n.startswith(("add_", "run_"))}
    assert public == listed


@pytest.mark.parametrize("cmd", COMMANDS, ids=lambda c: c.name)
def test_command_help(cmd, capsys):
    with pytest.raises(SystemExit) as exc:
        main([cmd.name, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: crlb {cmd.name} ")
    assert "".join(cmd.help.split()) in "".join(out.split())  # argparse rewraps it


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []


@pytest.mark.parametrize("path", sorted(CLI_DIR.glob("*.py")), ids=lambda p: p.name)
def test_the_cli_imports_only_public_names_of_other_subpackages(path):
    for module, names in _imports(path):
        if not module.startswith("crlb") or module.startswith("crlb._lib"):
            continue
        parts = module.split(".")
        assert not any(p.startswith("_") for p in parts), f"{path.name}: {module}"
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private, f"{path.name}: from {module} import {private}"


@pytest.mark.parametrize("family", FAMILIES)
def test_a_family_module_imports_no_other_cli_module_but_common(family):
    # no cycle: _main imports _commands, which imports a family module only when asked;
    # the shared helpers (_common, and _fit for the noise fitted to a CSV) import no family
    tree = ast.parse((CLI_DIR / f"{family}.py").read_text())
    relative = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level}
    assert relative <= {"_common", "_fit"}
    assert not any(m.startswith("crlb.cli") for m, _ in _imports(CLI_DIR / f"{family}.py"))
