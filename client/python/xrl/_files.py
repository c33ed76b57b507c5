"""Writing what the server sends to disk: artifact files and report bundles.

Names in a report bundle come from the server and are not trusted (the rules of xrlctl's
client/report_bundle.h): each path must be relative, made of [A-Za-z0-9._-] components that are
neither empty, "." nor ".."; no symlink at or above a file inside the output directory is
followed; nothing is written unless every check passes first; an existing file is replaced only
when the caller asks (overwrite=True). Every file is written to a fresh temporary name (O_EXCL |
O_NOFOLLOW) and renamed into place.
"""
import base64
import binascii
import json
import os
import re
import shutil
import stat

from xrl import errors

BUNDLE_FORMAT = "xrl.report_bundle"
_MAX_PATH_BYTES = 1024
_PATH_CHARS = re.compile(r"[A-Za-z0-9._/-]*\Z")


def check_bundle_path(path):
    """Raises xrl.InvalidArgument unless `path` may name a file of a report bundle."""
    def refuse(why):
        raise errors.InvalidArgument(f"unsafe path {path!r}: {why}")

    if not isinstance(path, str) or not path:
        refuse("empty or not a string")
    if len(path.encode("utf-8")) > _MAX_PATH_BYTES:
        refuse("longer than 1024 bytes")
    if path.startswith("/"):
        refuse("absolute")
    if not _PATH_CHARS.match(path):
        refuse("characters outside [A-Za-z0-9._/-]")
    for part in path.split("/"):
        if part == "":
            refuse("an empty component")
        if part in (".", ".."):
            refuse("a '.' or '..' component")


def parse_bundle(data):
    """[(path, bytes)] of a report bundle ({"format": "xrl.report_bundle", "files": [{"path",
    "base64"}, ...]}), every path checked; xrl.InvalidArgument for anything else."""
    not_a_bundle = errors.InvalidArgument(f"not a report bundle (format {BUNDLE_FORMAT})")
    try:
        bundle = json.loads(data)
    except (ValueError, RecursionError):
        raise not_a_bundle from None
    if (not isinstance(bundle, dict) or bundle.get("format") != BUNDLE_FORMAT
            or not isinstance(bundle.get("files"), list)):
        raise not_a_bundle
    files, seen = [], set()
    for f in bundle["files"]:
        if (not isinstance(f, dict) or not isinstance(f.get("path"), str)
                or not isinstance(f.get("base64"), str)):
            raise errors.InvalidArgument("report bundle: every file needs 'path' and 'base64'")
        path = f["path"]
        try:
            check_bundle_path(path)
        except errors.InvalidArgument as e:
            raise errors.InvalidArgument(f"report bundle: {e}") from None
        if path in seen:
            raise errors.InvalidArgument(f"report bundle: {path!r} is listed twice")
        seen.add(path)
        try:
            content = base64.b64decode(f["base64"], validate=True)
        except (binascii.Error, ValueError) as e:
            raise errors.InvalidArgument(f"report bundle: {path}: bad base64 ({e})") from None
        files.append((path, content))
    for path, _ in files:  # "a" and "a/b" cannot both be files
        parts = path.split("/")
        for k in range(1, len(parts)):
            prefix = "/".join(parts[:k])
            if prefix in seen:
                raise errors.InvalidArgument(
                    f"report bundle: {prefix!r} is both a file and a directory")
    return files


def _check_existing(out_dir, relative, overwrite):
    """Walks `relative` below `out_dir` through what exists: no component may be a symlink, every
    existing parent must be a directory, the file must not be a directory, nor exist at all
    unless `overwrite`."""
    at = out_dir
    parts = relative.split("/")
    for k, part in enumerate(parts):
        at = os.path.join(at, part)
        try:
            st = os.lstat(at)
        except FileNotFoundError:
            return  # nothing below it exists either
        last = k + 1 == len(parts)
        if stat.S_ISLNK(st.st_mode):
            raise errors.FailedPrecondition(f"{at!r} is a symlink: not writing through it")
        if not last and not stat.S_ISDIR(st.st_mode):
            raise errors.FailedPrecondition(f"{at!r} exists and is not a directory")
        if last and stat.S_ISDIR(st.st_mode):
            raise errors.FailedPrecondition(f"{at!r} is a directory")
        if last and not overwrite:
            raise errors.FailedPrecondition(f"{at!r} exists (pass overwrite=True to replace it)")


def write_file(path, content, overwrite=False):
    """Writes `content` (bytes) to `path` through a fresh temporary name beside it, then renames
    it into place (replacing an existing file only when `overwrite`; a symlink at `path` is
    replaced, never followed)."""
    path = os.fspath(path)
    if not overwrite and os.path.lexists(path):
        raise errors.FailedPrecondition(f"{path!r} exists (pass overwrite=True to replace it)")
    if os.path.isdir(path) and not os.path.islink(path):
        raise errors.FailedPrecondition(f"{path!r} is a directory")
    tmp = f"{path}.part.{os.getpid()}"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(content)
        if overwrite:
            os.replace(tmp, path)
        else:
            # link() fails if `path` appeared meanwhile: never replaced without being asked.
            try:
                os.link(tmp, path, follow_symlinks=False)
            except FileExistsError:
                raise errors.FailedPrecondition(
                    f"{path!r} exists (pass overwrite=True to replace it)") from None
            os.unlink(tmp)
    except BaseException:
        if os.path.lexists(tmp):
            os.unlink(tmp)
        raise


def _empty_report_dir(out_dir, overwrite):
    """xrlctl's rule for a report folder: a missing or empty `out_dir` is written into; a non-empty
    one is refused unless `overwrite`, and then only if it holds a report (a regular index.html),
    whose whole contents are removed first so no file of the earlier report stays beside the new
    ones. Symlinks inside are unlinked, never followed."""
    try:
        entries = os.listdir(out_dir)
    except FileNotFoundError:
        return
    if not entries:
        return
    if not overwrite:
        raise errors.FailedPrecondition(
            f"{out_dir!r} is not empty (pass overwrite=True to replace the report in it)")
    index = os.path.join(out_dir, "index.html")
    if not os.path.lexists(index) or not stat.S_ISREG(os.lstat(index).st_mode):
        raise errors.FailedPrecondition(
            f"{out_dir!r} is not empty and holds no report (index.html): not replacing it")
    for entry in entries:
        at = os.path.join(out_dir, entry)
        if os.path.isdir(at) and not os.path.islink(at):
            shutil.rmtree(at)
        else:
            os.unlink(at)


def write_bundle(data, out_dir, overwrite=False):
    """Writes every file of a report bundle under `out_dir` (created; it may itself be a symlink:
    the caller named it). Returns the relative paths written, in the bundle's order. Nothing is
    written unless every path passes the checks above first."""
    out_dir = os.fspath(out_dir)
    files = parse_bundle(data)
    for path, _ in files:
        _check_existing(out_dir, path, overwrite)
    _empty_report_dir(out_dir, overwrite)
    written = []
    for path, content in files:
        full = os.path.join(out_dir, path)
        os.makedirs(os.path.dirname(full) or ".", exist_ok=True)
        write_file(full, content, overwrite=overwrite)
        written.append(path)
    return written
