"""A child interpreter the studio talks to over two pipes (the render process, the model readers).

A fresh ``python -m MODULE FD_IN FD_OUT ...`` rather than multiprocessing's
spawn, which re-imports the caller's main module; requests and replies are
pickled over the pipes (``multiprocessing.connection``).
"""
from __future__ import annotations

import os
import subprocess
import sys


class Duplex:
    """Two one-way connections (pipes) used as one."""

    def __init__(self, incoming, outgoing):
        self.incoming, self.outgoing = incoming, outgoing

    def send(self, obj) -> None:
        self.outgoing.send(obj)

    def recv(self):
        return self.incoming.recv()

    def poll(self, timeout: float) -> bool:
        return self.incoming.poll(timeout)

    def close(self) -> None:
        for c in (self.incoming, self.outgoing):
            try:
                c.close()
            except OSError:
                pass


def spawn(module: str, *args: str, env: dict | None = None) -> tuple[subprocess.Popen, Duplex]:
    """Start ``python -m module FD_IN FD_OUT *args``; its process and the pipes to it."""
    from multiprocessing.connection import Connection
    to_child_r, to_child_w = os.pipe()
    to_parent_r, to_parent_w = os.pipe()
    try:
        proc = subprocess.Popen([sys.executable, "-m", module, str(to_child_r), str(to_parent_w), *args],
                                pass_fds=(to_child_r, to_parent_w), stdin=subprocess.DEVNULL, close_fds=True,
                                env=env)
    except BaseException:
        for fd in (to_child_w, to_parent_r):
            os.close(fd)
        raise
    finally:
        os.close(to_child_r)
        os.close(to_parent_w)
    return proc, Duplex(Connection(to_parent_r, writable=False), Connection(to_child_w, readable=False))
