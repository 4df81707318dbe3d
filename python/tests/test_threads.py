"""The GIL is released while rendering, and Ctrl-C stops a long render."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import dasray


@pytest.fixture(scope="module")
def head():
    vol = dasray.phantom("shepp-logan", 128)
    dasray.render(vol, mode="das", size=(8, 8))  # build the cached gradient table and macrocells
    return vol


def test_python_runs_while_a_render_holds_no_gil(head):
    """Load-independent proof that the GIL is released: bytecode runs in another thread."""
    done = threading.Event()
    count = [0]

    def spin():
        while not done.is_set():
            count[0] += 1

    spinner = threading.Thread(target=spin)
    spinner.start()
    time.sleep(0.05)
    before = count[0]
    dasray.render(head, mode="das", size=(256, 256), threads=1, step=0.25)
    during = count[0] - before
    done.set()
    spinner.join()
    assert during > 1000, f"the other thread ran {during} loop iterations during the render"


def test_two_threads_render_at_once(head):
    cores = os.cpu_count() or 1
    if cores < 2:
        pytest.skip("needs two cores")
    if os.getloadavg()[0] > cores - 1:
        pytest.skip(f"load average {os.getloadavg()[0]:.1f} on {cores} cores: no free core to overlap on "
                    "(the GIL test above still ran)")
    options = dict(mode="das", size=(256, 256), threads=1, step=0.25)

    def one():
        dasray.render(head, **options)

    walls = []
    for _ in range(3):  # best of three on a shared machine
        start = time.perf_counter()
        one()
        single = time.perf_counter() - start
        threads = [threading.Thread(target=one) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        walls.append((time.perf_counter() - start) / single)
    # Serialised by the GIL the pair would take 2x; overlapped it takes ~1x on two free cores.
    assert min(walls) < 1.6, f"two renders took {min(walls):.2f}x one render's wall time"


def test_keyboard_interrupt_stops_a_long_render(head):
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # about a minute of work on one thread, far more than the test waits
        dasray.render(head, mode="fixed", size=(2048, 2048), step=0.02, threads=1, no_skip_empty=True)
    elapsed = time.perf_counter() - start
    timer.join()
    assert elapsed < 0.3 + 1.0, f"the render returned {elapsed - 0.3:.2f} s after Ctrl-C"
    # the module still works afterwards
    assert dasray.render(head, size=(16, 16)).rgb.any()


def test_render_in_a_thread_is_not_interrupted_by_its_own_polling(head):
    result = {}
    t = threading.Thread(target=lambda: result.setdefault("r", dasray.render(head, size=(64, 64), threads=1)))
    t.start()
    t.join()
    assert result["r"].rgb.any() and not result["r"].stats.get("cancelled", False)
    assert np.array_equal(result["r"].rgb, dasray.render(head, size=(64, 64)).rgb)
