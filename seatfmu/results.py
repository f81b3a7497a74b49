"""Result directories: checked before a run, written whole or not at all.

Every command that writes results (``sweep``, ``random``, ``study``,
``crosscheck``) goes through here:

- :func:`check_out` is called before any computation: the directory exists
  (it is made) and a file can be created in it, or the run stops at once
  with one line naming the path.
- :func:`write` has the command's writer put every file into a hidden
  staging directory inside ``--out`` (``.partial-*``, same file system), so
  a full disk or a failing plot leaves the previous result untouched and
  no half-written file under a result's name. Only when every file is
  written and synced are the previous run's files removed, the new ones
  renamed into place, and ``manifest.json`` (name, size and SHA-256 of each
  file) written last. A directory whose ``manifest.json`` is missing, or
  whose files do not match it, is not a complete result (:func:`verify`).
- A directory holds one command's result and nothing else: :func:`check_out`
  (given the command) and :func:`write` refuse one that holds files seatfmu
  did not write there or another command's result, and one that another run
  is writing to (an advisory lock on ``.seatfmu.lock``, removed when the
  result is written and dropped by the kernel however the run ends), so a run never deletes or overwrites
  what is not its own.
- :func:`write_file` is the same promise for a command whose result is one
  file (``seatfmu fmu --out``, ``seatfmu ssp --out``): the target is absent or
  a regular file, written beside it under a hidden name and renamed over it.
- :class:`Checkpoint` keeps the finished points of a long run in a hidden
  ``.resume-<command>.jsonl`` inside ``--out`` so that ``--resume``
  continues an interrupted run; it is removed when the result is written.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import stat
import shutil
import tempfile
from datetime import datetime, timezone
from pathlib import Path

from .errors import UsageError

MANIFEST = "manifest.json"
_STAGE_PREFIX = ".partial-"
LOCK = ".seatfmu.lock"
# hidden files a run leaves or may leave in its own directory
_OURS_HIDDEN = (_STAGE_PREFIX, ".resume-", ".seatfmu-probe-", LOCK)
_locks: dict[str, int] = {}  # directory -> descriptor of its lock file held by this process


class OutputError(UsageError, ValueError):
    """An output directory that cannot take a result; the message names it."""


def _expand(text: str, flag: str) -> Path:
    """``~`` and ``~user`` expanded; an unknown user is the path's fault, said so."""
    try:
        return Path(text).expanduser()
    except RuntimeError:
        raise OutputError(f"{flag} {text}: no such user's home directory ({text.split('/')[0]})") from None


def check_out(out, flag: str = "--out", command: str | None = None, known: tuple[str, ...] = (),
              keep: tuple[str, ...] = ()) -> Path:
    """The output directory, made if needed and proven writable (a probe
    file is created and removed); raises OutputError naming the path.
    ``command``: also lock the directory for this run and check that it
    holds nothing but an earlier result of the same command (see
    :func:`claim`; ``known`` and ``keep`` as there)."""
    text = "" if out is None else os.fspath(out)
    if not text.strip():
        raise OutputError(f"{flag}: empty path (give a directory)")
    path = _expand(text, flag)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{flag} {text}: exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{flag} {text}: cannot create the directory ({exc.strerror or exc})") from None
    try:
        fd, probe = tempfile.mkstemp(prefix=".seatfmu-probe-", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"{flag} {text}: cannot write there ({exc.strerror or exc})") from None
    if command is not None:
        claim(path, command, flag, known, keep)
    return path


def claim(out, command: str, flag: str = "--out", known: tuple[str, ...] = (), keep: tuple[str, ...] = ()) -> None:
    """Make ``out`` this run's: lock it (another run writing there is
    refused, not waited for) and refuse it if it holds anything that is not
    an earlier result of ``command``: a file seatfmu did not write there, or
    another command's result. ``known``: the names of the command's result
    files, its own where its manifest stands (a user's file of such a name
    in a directory without one is refused); ``keep``: files the run itself
    writes beside its result (a log), always its own.
    The lock is held until :func:`write` ends or the process does."""
    out = Path(out)
    key = os.path.realpath(out)
    while key not in _locks:
        fd = os.open(out / LOCK, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip()
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EACCES):
                raise OutputError(f"{flag} {out}: another seatfmu run is writing there"
                                  + (f" (process {holder})" if holder else "") + "; wait for it or choose another directory") from None
            raise
        try:
            current = os.stat(out / LOCK, follow_symlinks=False).st_ino
        except FileNotFoundError:
            current = None
        if current != os.fstat(fd).st_ino:  # the run before us removed it as we opened it: take the new one
            os.close(fd)
            continue
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        _locks[key] = fd
    try:
        _check_owned(out, command, flag, known, keep)
    except OutputError:
        release(out)
        raise


def release(out) -> None:
    """Give up this process's lock on ``out`` (if it holds one)."""
    key = os.path.realpath(out)
    fd = _locks.pop(key, None)
    if fd is not None:
        # removed while still held: a run that opened it meanwhile sees it gone and takes a new one
        try:
            os.unlink(os.path.join(key, LOCK))
        except OSError:
            pass
        os.close(fd)


def release_all() -> None:
    """Give up every lock this process holds (a command that ends without writing)."""
    for key in list(_locks):
        release(key)


def _check_owned(out: Path, command: str, flag: str, known: tuple[str, ...], keep: tuple[str, ...]) -> None:
    manifest = read_manifest(out)
    if (out / MANIFEST).exists() and manifest is None:
        raise OutputError(f"{flag} {out}: {MANIFEST} is unreadable; not a seatfmu result to replace "
                          "(remove it or choose another directory)")
    if manifest is not None and not isinstance(manifest.get("command"), str):
        # e.g. an older seatfmu's verify directory (its manifest listed finished jobs, not files)
        raise OutputError(f"{flag} {out}: its {MANIFEST} names no seatfmu command (an older seatfmu's result, "
                          f"or not seatfmu's); `seatfmu {command}` will not replace it (remove it or choose "
                          "another directory)")
    if manifest is not None and manifest.get("command") != command:
        raise OutputError(f"{flag} {out}: holds a result of `seatfmu {manifest.get('command')}`; "
                          f"`seatfmu {command}` will not replace it (choose another directory)")
    listed = set((manifest or {}).get("files", {})) | {MANIFEST, *keep}
    if manifest is not None:
        listed |= set(known)  # its own result is there: the names it writes are its own
    foreign = sorted(entry.name for entry in os.scandir(out)
                     if entry.name not in listed and not entry.name.startswith(_OURS_HIDDEN))
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise OutputError(f"{flag} {out}: holds files seatfmu did not write there ({shown}); "
                          "choose an empty or new directory")


def check_file(target, flag: str = "--out") -> Path:
    """A one-file result's target checked before any work: a file name in an
    existing directory, absent or a regular file (a directory, a device node,
    a FIFO or a socket there is refused, naming it)."""
    text = "" if target is None else os.fspath(target)
    if not text.strip() or text.endswith(("/", os.sep)):
        raise OutputError(f"{flag} {text!r}: give a file name, not a directory")
    path = _expand(text, flag)
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise OutputError(f"{flag} {text}: {exc.strerror or exc}") from None
    if mode is not None and stat.S_ISDIR(mode):
        raise OutputError(f"{flag} {text}: is a directory; give a file name, not a directory")
    if mode is not None and not stat.S_ISREG(mode):
        raise OutputError(f"{flag} {text}: exists and is not a regular file (a device, FIFO, socket or link); "
                          "seatfmu writes only over its own kind of file")
    if not path.parent.is_dir():
        raise OutputError(f"{flag} {text}: no such directory {path.parent}")
    if not os.access(path.parent, os.W_OK):
        raise OutputError(f"{flag} {text}: directory {path.parent} is not writable")
    return path


def write_file(target, produce, flag: str = "--out") -> Path:
    """Write a one-file result: ``produce(path)`` writes it at a hidden
    temporary name beside ``target``, which is then renamed over it, so the
    target is the whole new file or untouched (the temporary file goes on
    failure). ``target`` must be absent or a regular file (:func:`check_file`)."""
    path = check_file(target, flag)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise OutputError(f"{flag} {target}: cannot write in {path.parent} ({exc.strerror or exc})") from None
    try:
        produce(Path(tmp))
        _sync(Path(tmp))
        os.replace(tmp, path)
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)
    return path


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _sync(path: Path) -> None:
    with open(path, "rb+") as f:
        os.fsync(f.fileno())


def read_manifest(out) -> dict | None:
    """The manifest of a result directory, or None if there is none (or it is unreadable)."""
    try:
        manifest = json.loads((Path(out) / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    return manifest if isinstance(manifest, dict) else None


def verify(out) -> list[str]:
    """What is wrong with a result directory: [] for a complete result
    (manifest present, every file it lists there with its size and checksum)."""
    manifest = read_manifest(out)
    if manifest is None:
        return [f"{Path(out) / MANIFEST}: missing or unreadable (not a complete result)"]
    problems = []
    for name, entry in manifest.get("files", {}).items():
        path = Path(out) / name
        if not path.is_file():
            problems.append(f"{path}: missing")
        elif path.stat().st_size != entry["bytes"] or _sha256(path) != entry["sha256"]:
            problems.append(f"{path}: changed since it was written")
    return problems


def write(out, command: str, writer, known: tuple[str, ...] = (), keep: tuple[str, ...] = ()) -> dict:
    """Write a result: ``writer(directory)`` writes its files into a staging
    directory and returns ``{key: path}``; they are moved into ``out``
    together with ``manifest.json`` (written last). ``known``: every file
    name the command may write, removed from ``out`` when the new result
    goes in (with those the previous manifest lists), so that no file of an
    earlier run is left beside the new ones. ``keep``: files the command
    writes beside its result during the run (a log), its own but left as
    they are. The directory must be this command's (:func:`claim`). Returns ``{key: final path}``
    (plus ``"manifest"``). On any failure nothing in ``out`` changes."""
    from . import __version__

    out = check_out(out, command=command, known=known, keep=keep)
    stage = Path(tempfile.mkdtemp(prefix=_STAGE_PREFIX, dir=out))
    try:
        staged = {key: Path(p) for key, p in writer(stage).items()}
        for path in staged.values():
            if path.parent != stage:
                raise RuntimeError(f"{path}: a result file written outside its staging directory")
            _sync(path)
        entries = {p.name: {"bytes": p.stat().st_size, "sha256": _sha256(p)} for p in staged.values()}
        old = read_manifest(out) or {}
        # from here on the directory holds no complete result until the new manifest is written
        (out / MANIFEST).unlink(missing_ok=True)
        for name in {*old.get("files", {}), *known} - set(entries):
            if "/" not in name and name != MANIFEST:
                (out / name).unlink(missing_ok=True)
        final = {}
        for key, path in staged.items():
            os.replace(path, out / path.name)
            final[key] = out / path.name
        manifest = {"command": command, "seatfmu_version": __version__,
                    "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                    "files": dict(sorted(entries.items()))}
        tmp = stage / MANIFEST
        tmp.write_text(json.dumps(manifest, indent=2) + "\n")
        _sync(tmp)
        os.replace(tmp, out / MANIFEST)
        final["manifest"] = out / MANIFEST
        return final
    finally:
        shutil.rmtree(stage, ignore_errors=True)
        release(out)


class ResumeError(UsageError, ValueError):
    """A checkpoint that does not belong to the run asked to resume."""


class Checkpoint:
    """Finished points of a run, one JSON line each, after a header line
    holding the run's fingerprint (a hash of everything that decides its
    results), each with a checksum that a resume checks (a corrupt or edited
    line is refused, naming it; only a last line cut short is dropped). ``resume=False`` starts afresh; ``resume=True`` keeps the
    points of an earlier run with the same fingerprint (and refuses one with
    another). Floats survive the JSON round trip exactly, so a resumed run
    writes the same files as an uninterrupted one."""

    def __init__(self, out, command: str, identity, resume: bool = False):
        self.path = Path(out) / f".resume-{command}.jsonl"
        self.fingerprint = hashlib.sha256(json.dumps(identity, sort_keys=True, default=repr).encode()).hexdigest()
        self.done: dict[str, object] = {}
        self.resumed = False
        if resume and self.path.is_file():
            lines = self.path.read_bytes().decode("utf-8", errors="replace").splitlines()
            try:
                header = json.loads(lines[0]) if lines else {}
            except ValueError:
                header = {}
            if not isinstance(header, dict) or header.get("fingerprint") != self.fingerprint:
                raise ResumeError(f"{self.path} belongs to a run with other parameters or settings "
                                  "(start over without resuming)")
            for number, line in enumerate(lines[1:], start=2):
                try:
                    entry = json.loads(line)
                except ValueError:
                    if number == len(lines):  # the last line, cut short by the interruption
                        break
                    entry = None
                if not (isinstance(entry, dict) and isinstance(entry.get("key"), str) and "value" in entry
                        and entry.get("sha256") == self._digest(entry["key"], entry["value"])):
                    raise ResumeError(f"{self.path} line {number}: corrupt or edited (its checksum does "
                                      "not match); start over without resuming")
                self.done[entry["key"]] = entry["value"]
            self.resumed = True
            self._file = open(self.path, "a")
        else:
            self._file = open(self.path, "w")
            self._file.write(json.dumps({"command": command, "fingerprint": self.fingerprint}) + "\n")
            self._file.flush()

    def get(self, key: str):
        return self.done.get(key)

    def _digest(self, key: str, value) -> str:
        """A line's checksum, bound to the run: an edited number or a line from another run is refused."""
        return hashlib.sha256(json.dumps([self.fingerprint, key, value], sort_keys=True).encode()).hexdigest()

    def put(self, key: str, value) -> None:
        self.done[key] = value
        self._file.write(json.dumps({"key": key, "value": value, "sha256": self._digest(key, value)}) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()

    def remove(self) -> None:
        """The result is written: the checkpoint is no longer needed."""
        self.close()
        self.path.unlink(missing_ok=True)
