"""Tests of crlb.cli, one module per command family (as in crlb/cli)."""

from crlb.cli import main


def run(capsys, *argv):
    """``crlb ARGV...`` in-process: the exit status, stdout and stderr."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err
