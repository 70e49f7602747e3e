"""The fd-level silencer: PyBullet's C output goes nowhere, everyone else's output survives."""

from __future__ import annotations

import os
import threading

from btcbr.sim.quiet import quiet


def test_quiet_swallows_fd_output_and_restores_it(capfd):
    with quiet():
        os.write(1, b"hidden\n")
        with quiet():  # nested: only the outer exit restores
            os.write(1, b"hidden too\n")
        os.write(1, b"still hidden\n")
    os.write(1, b"visible\n")
    assert capfd.readouterr().out == "visible\n"


def test_quiet_from_two_threads_leaves_stdout_working(capfd):
    barrier = threading.Barrier(2)

    def work() -> None:
        with quiet():
            barrier.wait(timeout=5)  # both threads inside at once
            os.write(1, b"x")
        for _ in range(50):
            with quiet():
                os.write(1, b"x")

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    os.write(1, b"after\n")
    assert capfd.readouterr().out == "after\n"
