"""Where the tour-guide socket lives, and how it is claimed safely.

The default path is ``$XDG_RUNTIME_DIR/robias/guide.sock`` (the user's runtime directory,
private by the XDG specification), else ``<temp dir>/robias-<uid>/guide.sock``. The socket's
directory must be one only its owner can enter: a missing one is created with mode 0700, an
existing one must be ours and closed to group and others, or we refuse (someone else's
directory in ``/tmp`` could let them replace the socket). The socket itself is made 0600.

A socket file already at the path is probed: nobody answering means a dead server's stale
socket, which is replaced; a live server is refused with its PID (the peer credentials of the
probe connection).

Examples
--------
>>> import os
>>> default_socket_path({"XDG_RUNTIME_DIR": "/run/user/1000"}).as_posix()
'/run/user/1000/robias/guide.sock'
>>> default_socket_path({}).name
'guide.sock'
"""

from __future__ import annotations

import contextlib
import os
import socket
import stat
import struct
import tempfile
from collections.abc import Mapping
from pathlib import Path

SOCKET_NAME = "guide.sock"
ENV_SOCKET = "ROBIAS_GUIDE_SOCKET"
"""Environment variable that names the socket for ``robias serve``, ``console`` and ``guide``."""

_SUN_PATH_MAX = 107  # bytes of sockaddr_un.sun_path, less the terminating NUL (Linux)


class EndpointError(Exception):
    """The socket cannot be served at this path; the message says why and what to do."""


class AlreadyServed(EndpointError):
    """A live server answers on the socket already."""

    def __init__(self, path: Path, pid: int | None):
        who = f"PID {pid}" if pid else "another live process"
        super().__init__(f"{path}: already served by {who}")
        self.path, self.pid = path, pid


def default_socket_path(environ: Mapping[str, str] | None = None) -> Path:
    """The socket path to use when none is given (see the module docstring)."""
    env = os.environ if environ is None else environ
    if env.get(ENV_SOCKET):
        return Path(env[ENV_SOCKET])
    runtime = env.get("XDG_RUNTIME_DIR")
    if runtime:
        return Path(runtime) / "robias" / SOCKET_NAME
    return Path(tempfile.gettempdir()) / f"robias-{os.getuid()}" / SOCKET_NAME


def private_dir(directory: Path) -> None:
    """Make sure ``directory`` exists, is ours and only we can enter it (mode 0700 when new).

    Raises
    ------
    EndpointError
        It is not a directory (or a symbolic link), it belongs to someone else, or group or
        others may use it.
    """
    try:
        directory.mkdir(mode=0o700, parents=False)
        os.chmod(directory, 0o700)  # whatever the umask made of it
        return
    except FileExistsError:
        pass
    except FileNotFoundError:
        raise EndpointError(f"{directory}: no such directory to hold the socket "
                            f"(create its parent, or leave --socket out)") from None
    except OSError as exc:
        raise EndpointError(f"{directory}: cannot create it: {exc.strerror}") from None
    st = os.lstat(directory)
    if stat.S_ISLNK(st.st_mode) or not stat.S_ISDIR(st.st_mode):
        raise EndpointError(f"{directory}: not a directory (a link or a file); the socket "
                            "needs a private directory")
    if st.st_uid != os.getuid():
        raise EndpointError(f"{directory}: belongs to user {st.st_uid}, not to you; the socket "
                            "needs a directory of your own")
    if st.st_mode & 0o077:
        raise EndpointError(f"{directory}: group or others may enter it (mode "
                            f"{stat.S_IMODE(st.st_mode):04o}); use a directory only you can "
                            f"enter (chmod 700 {directory}), or leave --socket out")


def peer_pid(sock: socket.socket) -> int | None:
    """The PID of the process at the other end of a connected Unix socket (Linux), or None."""
    opt = getattr(socket, "SO_PEERCRED", None)
    if opt is None:
        return None
    try:
        creds = sock.getsockopt(socket.SOL_SOCKET, opt, struct.calcsize("3i"))
    except OSError:
        return None
    pid, _uid, _gid = struct.unpack("3i", creds)
    return pid or None


def probe(path: Path, timeout_s: float = 1.0) -> int | None:
    """Whether a server answers at ``path``: its PID (0 when unknown), or None for no one."""
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(timeout_s)
    try:
        s.connect(os.fspath(path))
    except (ConnectionRefusedError, FileNotFoundError):
        return None
    except OSError as exc:
        raise EndpointError(f"{path}: cannot probe the socket: {exc.strerror or exc}") from None
    else:
        return peer_pid(s) or 0
    finally:
        s.close()


def bind(path: Path, backlog: int = 16) -> socket.socket:
    """A listening Unix socket at ``path``, mode 0600, in a private directory.

    A stale socket file (no one listening) is replaced; a live server, or a file that is not
    a socket, is refused.

    Raises
    ------
    AlreadyServed
        A live server answers at ``path``.
    EndpointError
        Anything else that keeps us from serving there.
    """
    path = Path(path).absolute()
    if len(os.fsencode(path)) > _SUN_PATH_MAX:
        raise EndpointError(f"{path}: too long for a Unix socket path "
                            f"({len(os.fsencode(path))} bytes, at most {_SUN_PATH_MAX})")
    private_dir(path.parent)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    if st is not None:
        if not stat.S_ISSOCK(st.st_mode):
            raise EndpointError(f"{path}: exists and is not a socket; not replacing it")
        pid = probe(path)
        if pid is not None:
            raise AlreadyServed(path, pid)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)  # a dead server's socket
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    old = os.umask(0o177)  # the socket is born 0600: there is no moment it is open wider
    try:
        sock.bind(os.fspath(path))
    except OSError as exc:
        sock.close()
        raise EndpointError(f"{path}: cannot bind: {exc.strerror or exc}") from None
    finally:
        os.umask(old)
    os.chmod(path, 0o600)
    sock.listen(backlog)
    sock.setblocking(False)
    return sock


def identity(path: Path) -> tuple[int, int] | None:
    """(device, inode) of the file at ``path``, to know later whether it is still ours."""
    try:
        st = os.lstat(path)
    except OSError:
        return None
    return (st.st_dev, st.st_ino)


def release(path: Path, ident: tuple[int, int] | None) -> None:
    """Remove the socket file at ``path`` if it is still the one we bound (``ident``)."""
    if ident is not None and identity(path) == ident:
        with contextlib.suppress(OSError):
            os.unlink(path)
