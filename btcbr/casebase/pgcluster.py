"""A throwaway PostgreSQL server for tests and benchmarks: `initdb` + `pg_ctl` in a temp folder.

It listens on a unix socket in that folder only (no TCP port, so several run side by side).
PostgreSQL refuses to run as root: as root the server runs as the unprivileged `postgres` user
(which the Debian `postgresql` package creates) through `runuser`, and the folder is handed to
it. The binaries come from /usr/lib/postgresql/*/bin (Debian), else from PATH.
"""

from __future__ import annotations

import glob
import os
import pwd
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HOW_TO_GET = ("install the PostgreSQL server (Debian/Ubuntu: apt-get install postgresql; "
              ".ci/run does it)")


def binaries() -> Path | None:
    """The folder with initdb and pg_ctl (the newest Debian version first), or None."""
    def version(folder: str) -> int:
        name = Path(folder).parent.name
        return int(name) if name.isdigit() else 0

    found = sorted(glob.glob("/usr/lib/postgresql/*/bin"), key=version, reverse=True)
    on_path = shutil.which("pg_ctl")
    for folder in [*found, *([str(Path(on_path).parent)] if on_path else [])]:
        if all(os.access(Path(folder, b), os.X_OK) for b in ("initdb", "pg_ctl", "postgres")):
            return Path(folder)
    return None


def unavailable() -> str | None:
    """Why a throwaway server cannot start here (None: it can)."""
    if binaries() is None:
        return f"no PostgreSQL server binaries (initdb, pg_ctl): {HOW_TO_GET}"
    if os.geteuid() == 0:
        try:
            pwd.getpwnam("postgres")
        except KeyError:
            return f"running as root and there is no 'postgres' user to run the server: " \
                   f"{HOW_TO_GET}"
    return None


class Cluster:
    """`with Cluster() as pg: url = pg.create("name")` — stopped and deleted on exit."""

    def __init__(self) -> None:
        reason = unavailable()
        bin_dir = binaries()
        if reason or bin_dir is None:
            raise RuntimeError(reason)
        self.bin = bin_dir
        self._watchdog: subprocess.Popen[bytes] | None = None
        self.root = Path(tempfile.mkdtemp(prefix="btcbr-pg-"))
        self.data = self.root / "data"
        self._as_postgres = os.geteuid() == 0
        os.chmod(self.root, 0o755)  # the server (another user) makes its socket here
        if self._as_postgres:
            entry = pwd.getpwnam("postgres")
            os.chown(self.root, entry.pw_uid, entry.pw_gid)
        try:
            self._run("initdb", "-D", str(self.data), "-A", "trust", "-U", "postgres",
                      "-E", "UTF8", "--no-sync", "--no-instructions")
        except BaseException:
            shutil.rmtree(self.root, ignore_errors=True)
            raise
        self._databases = 0

    def _run(self, tool: str, *args: str) -> None:
        command = [str(self.bin / tool), *args]
        if self._as_postgres:
            command = ["runuser", "-u", "postgres", "--", *command]
        done = subprocess.run(command, capture_output=True, text=True, timeout=120)
        if done.returncode != 0:
            raise RuntimeError(f"{tool} failed: {(done.stderr or done.stdout).strip()[-500:]}")

    def start(self) -> None:
        options = (f"-k {self.root} -c listen_addresses='' -c fsync=off "
                   "-c synchronous_commit=off -c full_page_writes=off -c max_connections=60")
        self._run("pg_ctl", "-D", str(self.data), "-w", "-t", "60", "-o", options,
                  "-l", str(self.root / "server.log"), "start")
        if self._watchdog is None:
            self._watchdog = subprocess.Popen(
                [sys.executable, "-c", _WATCHDOG, str(os.getpid()), str(self.root),
                 str(self.bin / "pg_ctl"), "1" if self._as_postgres else ""],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                start_new_session=True)

    def stop(self, mode: str = "fast") -> None:
        self._run("pg_ctl", "-D", str(self.data), "-w", "-m", mode, "stop")

    def url(self, database: str = "postgres", password: str | None = None) -> str:
        user = "postgres" + (f":{password}" if password else "")
        return f"postgresql://{user}@/{database}?host={self.root}"

    def create(self, name: str | None = None) -> str:
        """A new empty database; its URL."""
        import psycopg

        self._databases += 1
        name = name or f"btcbr_{self._databases}"
        with psycopg.connect(self.url(), autocommit=True) as conn:
            conn.execute(f'CREATE DATABASE "{name}"')
        return self.url(name)

    def close(self) -> None:
        try:
            self.stop("immediate")
        except RuntimeError:
            pass  # already stopped
        shutil.rmtree(self.root, ignore_errors=True)
        if self._watchdog is not None:
            self._watchdog.kill()
            self._watchdog.wait()
            self._watchdog = None

    def __enter__(self) -> Cluster:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# Stops the server and deletes its folder when the process that started it dies without
# closing it (a test run killed by a timeout or SIGKILL must not leave a server behind).
_WATCHDOG = """
import os, shutil, subprocess, sys, time
owner, root, pg_ctl, as_postgres = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
while True:
    time.sleep(1)
    try:
        os.kill(owner, 0)
    except ProcessLookupError:
        break
command = [pg_ctl, "-D", os.path.join(root, "data"), "-w", "-m", "immediate", "stop"]
subprocess.run(["runuser", "-u", "postgres", "--", *command] if as_postgres else command,
               capture_output=True, timeout=60)
shutil.rmtree(root, ignore_errors=True)
"""
