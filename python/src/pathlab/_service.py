"""Finding pathlab's service, or starting one.

A client given no address reads PATHLAB_GRPC (host:port of the gRPC server),
PATHLAB_URL (the REST base URL) and PATHLAB_TOKEN; with neither address set it
starts `pathlab serve` itself (an in-memory store, no workers unless asked,
loopback ports the OS picks), as scripts/mujoco_barn.py does, and stops it
when the interpreter exits. The binary is PATHLAB_BIN, else `pathlab` on PATH,
else the repository's (or the working directory's) target/release or
target/debug build.
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import subprocess
import threading
from dataclasses import dataclass

_REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


class ServiceError(RuntimeError):
    """No service could be reached or started."""


@dataclass(frozen=True)
class Address:
    """Where a pathlab service listens."""

    grpc: str
    """host:port of its gRPC server."""
    url: str | None
    """Its REST base URL (`http://host:port`), if known."""
    token: str | None
    """The bearer token its writes need, if it has one."""


def binary() -> str:
    """The `pathlab` binary to start."""
    candidates = [
        os.environ.get("PATHLAB_BIN"),
        shutil.which("pathlab"),
        os.path.join(_REPO, "target", "release", "pathlab"),
        os.path.join(_REPO, "target", "debug", "pathlab"),
        # An installed package run from the repository.
        os.path.join(os.getcwd(), "target", "release", "pathlab"),
        os.path.join(os.getcwd(), "target", "debug", "pathlab"),
    ]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise ServiceError(
        "no pathlab service to reach: set PATHLAB_GRPC (and PATHLAB_URL) to a running "
        "`pathlab serve`, or PATHLAB_BIN to a pathlab binary to start (none on PATH)"
    )


class Server:
    """A `pathlab serve` child process on loopback; stopped by `stop()` or at exit."""

    def __init__(self, workers: int = 0, extra: list[str] | None = None) -> None:
        args = [
            binary(), "serve", "--http", "127.0.0.1:0", "--grpc", "127.0.0.1:0",
            "--db", "sqlite::memory:", "--workers", str(workers), "--log-format", "json",
            *(extra or []),
        ]
        self.process = subprocess.Popen(
            args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE, text=True,
        )
        assert self.process.stderr is not None
        for line in self.process.stderr:
            try:
                fields = json.loads(line).get("fields", {})
            except json.JSONDecodeError:
                continue
            if fields.get("message") == "listening":
                self.address = Address(
                    grpc=fields["grpc"], url=f"http://{fields['http']}", token=None
                )
                break
        else:
            raise ServiceError(f"{args[0]} serve exited ({self.process.wait()}) before listening")
        # Its log is read on (and dropped) so that it never blocks on a full pipe.
        threading.Thread(target=self._drain, daemon=True).start()
        atexit.register(self.stop)

    def _drain(self) -> None:
        assert self.process.stderr is not None
        for _ in self.process.stderr:
            pass

    def stop(self) -> None:
        """Stops the server (it finishes within its shutdown grace)."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()


_started: Server | None = None
_lock = threading.Lock()


def locate(grpc: str | None = None, url: str | None = None, token: str | None = None) -> Address:
    """The service to use: the arguments, else the environment, else one started here
    (once per process, shared by every client that needs it)."""
    global _started
    grpc = grpc or os.environ.get("PATHLAB_GRPC") or None
    url = url or os.environ.get("PATHLAB_URL") or None
    token = token or os.environ.get("PATHLAB_TOKEN") or None
    if grpc or url:
        if grpc is None:
            raise ServiceError(
                f"PATHLAB_URL is {url} but PATHLAB_GRPC is unset: episodes and most calls "
                "go over gRPC; set PATHLAB_GRPC to the server's gRPC host:port"
            )
        if grpc.startswith("http://"):
            grpc = grpc[len("http://"):]
        return Address(grpc=grpc, url=url.rstrip("/") if url else None, token=token)
    with _lock:
        if _started is None or _started.process.poll() is not None:
            _started = Server(workers=os.cpu_count() or 1)
        return _started.address
