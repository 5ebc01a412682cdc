"""crlb._lib.files: every input file read one way, every failure a CrlbError with its location."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import pytest

from crlb._lib import files
from crlb._lib.files import parse_json, parse_toml, parse_yaml, read_json, read_text
from crlb.errors import AlmanacFormatError, CrlbError, InvalidNetworkError, InvalidParameterError


def located(exc) -> tuple:
    return exc.path, exc.line, exc.column


# ------------------------------------------------------------------------------ reading bytes


def test_a_utf8_file_is_read_and_a_byte_order_mark_skipped(tmp_path):
    p = tmp_path / "a.json"
    p.write_bytes('\ufeff{"a": "café"}'.encode())
    assert read_text(p) == '{"a": "café"}'
    assert read_json(p) == {"a": "café"}


def test_a_missing_file_a_directory_and_a_path_too_long(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"nope\.json: no such file$") as e:
        read_text(tmp_path / "nope.json")
    assert located(e.value) == (str(tmp_path / "nope.json"), None, None)
    with pytest.raises(InvalidParameterError, match="is a directory, not a file") as e:
        read_text(tmp_path)
    assert e.value.path == str(tmp_path)
    with pytest.raises(InvalidParameterError, match=r"cannot read it \(File name too long\)"):
        read_text(tmp_path / ("x" * 5000))
    with pytest.raises(InvalidParameterError, match="the path contains a NUL byte"):
        read_text("a\x00b.json")


def test_permission_denied(tmp_path, monkeypatch):
    p = tmp_path / "secret.json"
    p.write_text("{}")

    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(p))

    monkeypatch.setattr(files, "open", denied, raising=False)  # root reads any file: simulate
    with pytest.raises(InvalidParameterError, match=r"secret\.json: permission denied$") as e:
        read_text(p)
    assert e.value.path == str(p)


@pytest.mark.parametrize("path", [3, None, 1.5, ["a.json"], b"a.json"])
def test_a_path_must_be_a_path(path):
    """An int is not opened as a file descriptor; bytes are not a path here either."""
    with pytest.raises(InvalidParameterError, match="a file path must be a str or path-like") as e:
        read_text(path)
    assert e.value.param == "path"


def test_binary_and_latin1_bytes_name_the_offset_line_and_column(tmp_path):
    p = tmp_path / "net.json"
    p.write_bytes(b'{"nodes": [\n  {"id": "caf\xe9"}]}')  # latin-1 e-acute on line 2
    with pytest.raises(
        InvalidNetworkError, match=r"net\.json: line 2 column 14: not UTF-8 text: "
    ) as e:
        read_json(p, error=InvalidNetworkError)
    assert located(e.value) == (str(p), 2, 14)
    assert "byte 0xe9 at offset 25" in str(e.value) and "latin-1" in str(e.value)
    p.write_bytes(bytes(range(256)) * 8)
    with pytest.raises(InvalidParameterError, match=r"byte 0x80 at offset 128 .*binary file"):
        read_text(p)


def test_a_file_larger_than_its_limit_is_refused_before_it_is_read_whole(tmp_path):
    p = tmp_path / "big.toml"
    p.write_bytes(b"# " + b"x" * 2000)
    with pytest.raises(InvalidParameterError, match=r"larger than the 1000 bytes accepted for a "
                       r"noise file \(2002 bytes\)") as e:  # fmt: skip
        read_text(p, limit=1000, what="noise file")
    assert e.value.path == str(p)
    assert read_text(p, limit=2002).startswith("# x")


def test_dev_zero_is_refused_after_limit_bytes():
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    with pytest.raises(InvalidParameterError, match=r"larger than the 1\.0 MiB accepted"):
        read_text("/dev/zero", limit=2**20)


def test_the_limits_are_documented_numbers():
    assert files.MAX_DATA_BYTES == 512 * 2**20 and files.MAX_SETTINGS_BYTES == 16 * 2**20


def test_the_reader_chooses_the_error_class_or_factory(tmp_path):
    with pytest.raises(InvalidNetworkError):
        read_text(tmp_path / "x", error=InvalidNetworkError)

    def almanac(problem, *, path, line=None, column=None):
        return AlmanacFormatError(path, line, problem)

    with pytest.raises(AlmanacFormatError, match=r"x\.alm: no such file") as e:
        read_text(tmp_path / "x.alm", error=almanac)
    assert e.value.path == str(tmp_path / "x.alm")


# ------------------------------------------------------------------------------ parsing


def test_deep_nesting_is_an_error_not_a_recursion_error():
    deep = "[" * 100_000 + "]" * 100_000
    with pytest.raises(InvalidParameterError, match=r"deep\.json: nested too deeply to parse"):
        parse_json(deep, path="deep.json")
    deep = "[" * 5000 + "]" * 5000  # beyond the recursion limit; the pure-Python parsers are slow
    with pytest.raises(InvalidParameterError, match=r"deep\.toml: nested too deeply to parse"):
        parse_toml("a = " + deep, path="deep.toml")
    with pytest.raises(InvalidParameterError, match=r"deep\.yaml: nested too deeply to parse"):
        parse_yaml("a: " + deep, path="deep.yaml")
    assert parse_json("[" * 200 + "]" * 200, path="ok.json")  # deep but parseable


def test_a_huge_integer_is_an_error_without_advice_about_sys():
    for parse, text in ((parse_json, "1" * 5000), (parse_toml, "a = " + "1" * 5000),
                        (parse_yaml, "a: " + "1" * 5000)):  # fmt: skip
        with pytest.raises(InvalidParameterError, match=r"a number has more than 4300 digits$"):
            parse(text, path="n")


def test_repeated_keys_are_errors_in_every_format():
    with pytest.raises(InvalidParameterError, match="the key 'anchor' appears twice in one object"):
        parse_json('{"id": 0, "anchor": false, "anchor": true}', path="n.json")
    with pytest.raises(InvalidParameterError) as e:
        parse_toml("seed = 1\nseed = 2\n", path="n.toml")
    assert located(e.value)[1] == 2
    with pytest.raises(InvalidParameterError, match="appears twice in one mapping") as e:
        parse_yaml("scenario:\n  alpha: 0.5\n  alpha: 0.9\n", path="n.yaml")
    assert located(e.value) == ("n.yaml", 3, 3)


def test_syntax_errors_carry_line_and_column():
    with pytest.raises(InvalidParameterError, match=r"^a\.json: line 2 column 5: Expecting") as e:
        parse_json('{"a":\n    }', path="a.json")
    assert located(e.value) == ("a.json", 2, 5)
    with pytest.raises(InvalidParameterError, match=r"^a\.toml: line 2 column 5: ") as e:
        parse_toml("x = 1\ny = = 2\n", path="a.toml")
    assert located(e.value) == ("a.toml", 2, 5)
    with pytest.raises(InvalidParameterError, match=r"^a\.yaml: line 2 column 5: ") as e:
        parse_yaml("a: [1,\n b: }\n", path="a.yaml")
    assert located(e.value) == ("a.yaml", 2, 5)


def test_yaml_tags_build_no_python_object_and_run_nothing(tmp_path):
    marker = tmp_path / "pwned"
    for payload in (
        f'!!python/object/apply:os.system ["touch {marker}"]',
        f'a: !!python/object/apply:subprocess.check_call [["touch", "{marker}"]]',
        "a: !!python/name:os.system",
        "a: !!python/object:collections.OrderedDict {}",
    ):
        with pytest.raises(InvalidParameterError, match="could not determine a constructor"):
            parse_yaml(payload, path="evil.yaml")
    assert not marker.exists()


def test_yaml_aliases_are_refused():
    bomb = 'a: &a ["x", "x"]\nb: &b [*a, *a]\nc: &c [*b, *b]\n'
    with pytest.raises(InvalidParameterError, match=r"line 2 column 8: aliases \(\*name\)"):
        parse_yaml(bomb, path="bomb.yaml")
    assert parse_yaml("a: &a [1]\n", path="ok.yaml") == {"a": [1]}  # an anchor alone is harmless


def test_every_failure_is_a_crlb_error(tmp_path):
    """The fuzz layer checks this for random bytes; here the named cases, once each."""
    cases = [b"\xff\xfe", b"[" * 5000, b"{,}", b'{"a": 1, "a": 2}', b"1" * 5000]
    for i, data in enumerate(cases):
        p = tmp_path / f"c{i}.json"
        p.write_bytes(data)
        with pytest.raises(CrlbError) as e:
            read_json(p)
        assert e.value.path == str(p) and str(e.value).startswith(str(p))


def test_suffix_is_lower_case():
    assert files.suffix("RUN.YAML") == ".yaml" and files.suffix(Path("a.b.Toml")) == ".toml"
    assert files.suffix(3) == "" and os.fspath(Path("x"))  # not a path: no suffix
