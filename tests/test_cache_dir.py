"""Where dynval caches (issue 21, target 2): the platform's convention, DYNVAL_CACHE_DIR, the per-user fallback
with one note; and ``dynval cache --info`` / ``--clear`` over every place, the rendered URDF of each --set
variant included. In-process and fast; the compiled cache's own rules (concurrent fills, killed fills, read-only)
are in tests/test_compiled_cache.py."""

import json
import os
import stat
import sys
import tempfile
from pathlib import Path

import pytest

import dynval
from dynval.app import cache_command
from dynval.app.cli import main
from dynval.foundation import cache_dir

NOTE = "dynval: note: "


@pytest.fixture
def home(tmp_path, monkeypatch):
    """A fresh HOME, no DYNVAL_CACHE_DIR, XDG_CACHE_HOME, LOCALAPPDATA or NUMBA_CACHE_DIR."""
    for name in ("DYNVAL_CACHE_DIR", "XDG_CACHE_HOME", "LOCALAPPDATA", "NUMBA_CACHE_DIR"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "h"))
    return tmp_path / "h"


@pytest.mark.parametrize(("platform", "env", "expected"), [
    ("linux", {}, "h/.cache/dynval"),
    ("linux", {"XDG_CACHE_HOME": "{tmp}/xdg"}, "xdg/dynval"),
    ("linux", {"XDG_CACHE_HOME": "relative/xdg"}, "h/.cache/dynval"),  # the XDG spec: a relative path is ignored
    ("freebsd14", {}, "h/.cache/dynval"),
    ("darwin", {"XDG_CACHE_HOME": "{tmp}/xdg"}, "h/Library/Caches/dynval"),
    ("win32", {"LOCALAPPDATA": "{tmp}/local"}, "local/dynval/Cache"),
    ("win32", {}, "h/AppData/Local/dynval/Cache"),
    ("darwin", {"DYNVAL_CACHE_DIR": "{tmp}/mine"}, "mine"),
    ("win32", {"DYNVAL_CACHE_DIR": "{tmp}/mine", "LOCALAPPDATA": "{tmp}/local"}, "mine"),
])
def test_root_follows_the_platform_convention_and_dynval_cache_dir(home, monkeypatch, platform, env, expected):
    monkeypatch.setattr(sys, "platform", platform)
    for name, value in env.items():
        monkeypatch.setenv(name, value.format(tmp=home.parent))
    assert cache_dir.root() == home.parent / expected


def test_a_relative_dynval_cache_dir_is_made_absolute(home, monkeypatch):
    monkeypatch.chdir(home.parent)
    monkeypatch.setenv("DYNVAL_CACHE_DIR", "rel/c")
    assert cache_dir.root() == home.parent / "rel" / "c"


@pytest.fixture
def unwritable(home, monkeypatch):
    """DYNVAL_CACHE_DIR under a regular file (no directory can be made there), the temporary directory a fresh
    one (tempfile.tempdir); returns (DYNVAL_CACHE_DIR, the fallback root TMP/dynval-UID)."""
    blocker = home.parent / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("DYNVAL_CACHE_DIR", str(blocker / "c"))
    monkeypatch.setattr(tempfile, "tempdir", str(home.parent / "t"))
    (home.parent / "t").mkdir()
    return blocker / "c", home.parent / "t" / f"dynval-{os.getuid()}"


def test_unwritable_root_falls_back_to_a_private_directory_with_one_note(unwritable, capsys):
    """DYNVAL_CACHE_DIR under a regular file: both caches go to TMP/dynval-UID (mode 0700), one note for both."""
    wanted, fallback = unwritable
    assert cache_dir.directory("urdf") == fallback / "urdf"
    assert cache_dir.directory("numba") == fallback / "numba"
    assert stat.S_IMODE(fallback.stat().st_mode) == 0o700
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(NOTE), lines
    assert str(wanted) in lines[0] and str(fallback) in lines[0] and "DYNVAL_CACHE_DIR" in lines[0]


@pytest.mark.parametrize("squatter", ["link", "file"])
def test_fallback_that_is_not_the_users_own_directory_is_refused(home, unwritable, squatter):
    """A link (to another user's directory, say) or a file at TMP/dynval-UID: OSError, nothing written there."""
    (home.parent / "elsewhere").mkdir()
    spot = unwritable[1]
    if squatter == "link":
        spot.symlink_to(home.parent / "elsewhere")
    else:
        spot.write_text("")
    with pytest.raises(OSError):
        cache_dir.directory("urdf")
    assert not list((home.parent / "elsewhere").iterdir())


def test_rendered_urdfs_of_every_variant_follow_dynval_cache_dir(home, monkeypatch):
    """Before: DYNVAL_CACHE_DIR/urdf already (kept); the default and two --set variants, three files."""
    monkeypatch.setenv("DYNVAL_CACHE_DIR", str(home.parent / "c"))
    paths = {dynval.load("pelican", **p).urdf_path for p in ({}, {"m1": "7"}, {"m1": "8"})}
    assert {p.parent for p in paths} == {home.parent / "c" / "urdf"} and len(paths) == 3


# ----------------------------------------------------------------------------- dynval cache
@pytest.fixture
def filled(home, monkeypatch):
    """Every place dynval caches in, each holding something: 3 URDFs (pelican and two --set variants), numba files
    under the root, the fallback, NUMBA_CACHE_DIR/dynval, and the package's __pycache__ (one .nbi, one .nbc beside
    a .pyc that must stay). Returns {name: (files, bytes)} as written."""
    root = home.parent / "c"
    monkeypatch.setenv("DYNVAL_CACHE_DIR", str(root))
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(home.parent / "nb"))
    monkeypatch.setattr(tempfile, "tempdir", str(home.parent / "t"))
    monkeypatch.setattr(cache_dir, "PACKAGE_CACHE", home.parent / "pkg" / "__pycache__")
    urdfs = [dynval.load("pelican", **p).urdf_path for p in ({}, {"m1": "7"}, {"m1": "8"})]
    sizes = {"urdf": (3, sum(p.stat().st_size for p in urdfs))}
    for name, where, files in [
            ("numba", root / "numba" / "py3-numba0" / "core-ab", {"c.nbi": 10, "c.1.nbc": 1000, "c.lock": 0}),
            ("numba (fallback)", home.parent / "t" / f"dynval-{os.getuid()}" / "numba" / "x", {"c.nbi": 7}),
            ("numba (NUMBA_CACHE_DIR)", home.parent / "nb" / "dynval" / "x", {"c.nbi": 5, "c.1.nbc": 50}),
            ("numba (in the package, earlier dynval)", cache_dir.PACKAGE_CACHE, {"c.nbi": 3, "c.1.nbc": 30})]:
        where.mkdir(parents=True)
        for file, n in files.items():
            (where / file).write_bytes(b"x" * n)
        sizes[name] = (len(files), sum(files.values()))
    (cache_dir.PACKAGE_CACHE / "robot.cpython-311.pyc").write_bytes(b"python's own")
    return sizes


def _table(out):
    """{cache name: (files, bytes, path)} from ``dynval cache --info``'s table."""
    rows = {}
    for line in out.splitlines()[2:-1]:
        name, rest = line.strip().split("  ", 1)
        files, size, _, _, path = rest.split()
        rows[name] = (int(files), int(size), path)
    return rows


def test_cache_info_shows_every_cache_with_its_files_and_bytes(filled, capsys):
    assert main(["cache", "--info"]) == 0
    out = capsys.readouterr().out
    table = _table(out)
    assert {k: v[:2] for k, v in table.items()} == filled
    assert table["urdf"][2] == str(cache_dir.root() / "urdf")
    total = sum(b for _, b in filled.values())
    assert f"total {sum(f for f, _ in filled.values())} files, {total} bytes" in out.splitlines()[-1]


def test_cache_clear_removes_everything_and_says_what(filled, capsys, tmp_path):
    report = tmp_path / "cleared.json"
    assert main(["cache", "--clear", "--json", str(report)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == len(filled) and all(line.startswith("removed ") for line in out), out
    for name, (files, size) in filled.items():
        assert any(line.startswith(f"removed {name}: ") and f"({files} files, {size} bytes)" in line for line in out)
    records = json.loads(report.read_text())
    assert records["cleared"] and {r["name"]: (r["files"], r["bytes"], r["removed"]) for r in records["caches"]} == \
        {k: (*v, True) for k, v in filled.items()}
    assert [p.name for p in cache_dir.PACKAGE_CACHE.iterdir()] == ["robot.cpython-311.pyc"]
    assert main(["cache"]) == 0  # --info is the default
    assert {k: v[:2] for k, v in _table(capsys.readouterr().out).items()} == {"urdf": (0, 0), "numba": (0, 0)}
    assert main(["cache", "--clear"]) == 0
    assert capsys.readouterr().out.startswith("nothing to remove")


def test_cache_clear_that_cannot_remove_a_cache_exits_2_with_one_line_and_removes_the_rest(filled, monkeypatch,
                                                                                           capsys):
    def refuse(path):
        if Path(path).name == "urdf":
            raise PermissionError(13, "Permission denied", str(path))
        return real(path)

    real = cache_command.shutil.rmtree
    monkeypatch.setattr(cache_command.shutil, "rmtree", refuse)
    assert main(["cache", "--clear"]) == 2
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [f"dynval: error: cannot remove {cache_dir.root() / 'urdf'}: Permission denied"]
    assert len(captured.out.splitlines()) == len(filled) - 1
    assert not (cache_dir.root() / "numba").exists()


@pytest.mark.parametrize(("argv", "message"), [
    (["cache", "--info", "--clear"], "argument --clear: not allowed with argument --info"),
    (["cache", "--bogus"], "unrecognized arguments: --bogus"),
    (["cache", "--json"], "argument --json: expected one argument"),
])
def test_cache_bad_arguments_exit_2_with_one_line(home, capsys, argv, message):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("dynval: error: ") and message in err[0], err


def test_cache_json_to_a_missing_directory_exits_2_before_any_removal(filled, capsys, tmp_path):
    assert main(["cache", "--clear", "--json", str(tmp_path / "missing" / "x.json")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "--json" in err[0] and "no such directory" in err[0], err
    assert (cache_dir.root() / "urdf").is_dir()
