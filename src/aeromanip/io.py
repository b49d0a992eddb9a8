"""Output files written whole or not at all.

Every output goes to a temporary name beside its target and is renamed into place only when
complete, so that an interrupted or failed run leaves the previous files exactly as they were.
"""

from __future__ import annotations

import contextlib
import os
import signal
import tempfile
import threading
import uuid
from pathlib import Path

from aeromanip.errors import Error


class OutputError(Error, ValueError):
    """An output folder or file that cannot be written; the message names it."""


def check_output_folder(folder, names) -> None:
    """Create ``folder`` if needed and make sure that files can be created in it and that none of
    ``names`` in it is a folder; raises :class:`OutputError` naming the offending path."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise OutputError(f"{folder}: cannot write to this folder ({e.strerror or e})") from None
    for name in names:
        if (folder / name).is_dir():
            raise OutputError(f"{folder / name}: is a folder, not a file")


@contextlib.contextmanager
def _signals_deferred():
    """Hold back Ctrl-C (SIGINT) and SIGTERM until the block is done, then deliver them."""
    if threading.current_thread() is not threading.main_thread():  # only the main thread handles signals
        yield
        return
    caught = []
    previous = {sig: signal.signal(sig, lambda signum, _: caught.append(signum)) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for sig in dict.fromkeys(caught):
            signal.raise_signal(sig)


@contextlib.contextmanager
def atomic_paths(*paths):
    """Yield one temporary path beside each of ``paths`` (same suffix, so writers pick the same
    format), creating their folders. When the block succeeds, every temporary file is renamed
    onto its target, all of them or (with Ctrl-C held back meanwhile) none; when it fails or is
    interrupted (Ctrl-C, SIGTERM), the temporary files are removed and the targets left untouched;
    an OSError naming no file (a full disk) names the first target's folder."""
    paths = [Path(p) for p in paths]
    for p in paths:
        p.parent.mkdir(parents=True, exist_ok=True)
    tmps = [p.with_name(f".{p.stem}.{uuid.uuid4().hex[:12]}.tmp{p.suffix}") for p in paths]
    try:
        yield tmps
        with _signals_deferred():
            for tmp, p in zip(tmps, paths):
                os.replace(tmp, p)
    except OSError as e:
        if e.filename is None:  # a write's error names no file (a full disk): name the folder written to
            e.filename = str(paths[0].parent)
        raise
    finally:
        for tmp in tmps:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``, renamed onto it when the block succeeds (see
    :func:`atomic_paths`)."""
    with atomic_paths(path) as (tmp,):
        yield tmp


def read_text(path: Path, error: type[Error], what: str) -> str:
    """The UTF-8 text of the file ``path``; else ``error`` naming the file (``what`` says what it
    should have been: "a model file", "a scenario file")."""
    try:
        return Path(path).read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise error(f"{path}: file not found") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not {what}") from None
    except UnicodeDecodeError as e:
        raise error(f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise error(f"{path}: cannot read: {e.strerror}") from None
