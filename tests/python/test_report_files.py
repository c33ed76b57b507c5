"""The report-bundle writer refuses what xrlctl refuses (no server: hand-made bundles)."""
import base64
import json
import os

import pytest

import xrl
from xrl import _files


def _bundle(*files):
    return json.dumps({"format": "xrl.report_bundle", "files": [
        {"path": p, "base64": base64.b64encode(c).decode()} for p, c in files]}).encode()


def test_a_good_bundle_is_written_and_listed_in_order(tmp_path):
    out = tmp_path / "out"
    written = _files.write_bundle(_bundle(("index.html", b"<html>"), ("figures/a.svg", b"<svg>")),
                                  out)
    assert written == ["index.html", "figures/a.svg"]
    assert (out / "index.html").read_bytes() == b"<html>"
    assert (out / "figures" / "a.svg").read_bytes() == b"<svg>"
    assert not list(out.rglob("*.part.*"))


@pytest.mark.parametrize("path,why", [
    ("../escape.html", "'..'"), ("figures/../../x", "'..'"), ("/etc/passwd", "absolute"),
    ("a//b", "empty component"), ("./a", "'.'"), ("", "empty"), ("a b", "characters"),
    ("x" * 1025, "1024"), ("\u00e9.html", "characters"), ("a\\..\\b", "characters"),
])
def test_unsafe_paths_are_refused_before_anything_is_written(tmp_path, path, why):
    out = tmp_path / "out"
    with pytest.raises(xrl.InvalidArgument, match=why):
        _files.write_bundle(_bundle(("index.html", b"ok"), (path, b"evil")), out)
    assert not out.exists()
    assert not (tmp_path / "escape.html").exists()


@pytest.mark.parametrize("data,why", [
    (b"not json", "not a report bundle"),
    (json.dumps({"format": "other", "files": []}).encode(), "not a report bundle"),
    (json.dumps({"format": "xrl.report_bundle", "files": [{"path": "a"}]}).encode(), "base64"),
    (json.dumps({"format": "xrl.report_bundle", "files": [
        {"path": "a", "base64": "!!!"}]}).encode(), "bad base64"),
    (b"[" * 100000 + b"]" * 100000, "not a report bundle"),
])
def test_malformed_bundles_are_refused(tmp_path, data, why):
    with pytest.raises(xrl.InvalidArgument, match=why):
        _files.write_bundle(data, tmp_path / "out")


def test_duplicates_and_file_directory_clashes_are_refused(tmp_path):
    with pytest.raises(xrl.InvalidArgument, match="listed twice"):
        _files.write_bundle(_bundle(("a", b"1"), ("a", b"2")), tmp_path / "o1")
    with pytest.raises(xrl.InvalidArgument, match="both a file and a directory"):
        _files.write_bundle(_bundle(("a/b", b"1"), ("a", b"2")), tmp_path / "o2")


def test_symlinks_inside_out_dir_are_not_followed(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    os.symlink(outside, out / "figures")
    with pytest.raises(xrl.FailedPrecondition, match="symlink"):
        _files.write_bundle(_bundle(("index.html", b"ok"), ("figures/a.svg", b"x")), out)
    assert not list(outside.iterdir()) and not (out / "index.html").exists()
    os.unlink(out / "figures")
    os.symlink(outside / "target", out / "index.html")
    with pytest.raises(xrl.FailedPrecondition, match="symlink"):
        _files.write_bundle(_bundle(("index.html", b"ok"),), out, overwrite=True)
    assert not (outside / "target").exists()


def test_out_dir_itself_may_be_a_symlink(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    os.symlink(real, tmp_path / "alias")
    _files.write_bundle(_bundle(("index.html", b"ok"),), tmp_path / "alias")
    assert (real / "index.html").read_bytes() == b"ok"


def test_existing_files_are_replaced_only_when_asked(tmp_path):
    out = tmp_path / "out"
    _files.write_bundle(_bundle(("index.html", b"one"), ("b.txt", b"one")), out)
    (out / "b.txt").write_bytes(b"edited")
    with pytest.raises(xrl.FailedPrecondition, match="overwrite=True"):
        _files.write_bundle(_bundle(("index.html", b"two"), ("b.txt", b"two")), out)
    assert (out / "index.html").read_bytes() == b"one"  # nothing written: checked first
    assert (out / "b.txt").read_bytes() == b"edited"
    _files.write_bundle(_bundle(("index.html", b"two"), ("b.txt", b"two")), out, overwrite=True)
    assert (out / "b.txt").read_bytes() == b"two"


def test_a_directory_where_a_file_goes_is_refused(tmp_path):
    out = tmp_path / "out"
    (out / "index.html").mkdir(parents=True)
    with pytest.raises(xrl.FailedPrecondition, match="is a directory"):
        _files.write_bundle(_bundle(("index.html", b"x"),), out, overwrite=True)
    (out / "plain").write_text("file")
    with pytest.raises(xrl.FailedPrecondition, match="not a directory"):
        _files.write_bundle(_bundle(("plain/a.svg", b"x"),), out, overwrite=True)


def test_overwrite_replaces_the_report_folder_whole_and_only_a_report_folder(tmp_path):
    out = tmp_path / "out"
    _files.write_bundle(_bundle(("index.html", b"one"), ("figures/old.svg", b"one")), out)
    _files.write_bundle(_bundle(("index.html", b"two"),), out, overwrite=True)
    assert sorted(p.name for p in out.rglob("*")) == ["index.html"]  # no stale figure left
    assert (out / "index.html").read_bytes() == b"two"
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(xrl.FailedPrecondition, match="not empty"):
        _files.write_bundle(_bundle(("index.html", b"x"),), other)
    with pytest.raises(xrl.FailedPrecondition, match="holds no report"):
        _files.write_bundle(_bundle(("index.html", b"x"),), other, overwrite=True)
    assert (other / "notes.txt").read_text() == "mine" and not (other / "index.html").exists()
