"""The GIL is released while rendering, and Ctrl-C stops a long render."""
import hashlib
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


def pair_ratio(work, tries=3):
    """Best of `tries`: wall time of `work` in two threads at once over one call's wall time."""
    ratios = []
    for _ in range(tries):
        start = time.perf_counter()
        work()
        single = time.perf_counter() - start
        threads = [threading.Thread(target=work) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        ratios.append((time.perf_counter() - start) / single)
    return min(ratios)


def test_two_threads_render_at_once(head):
    cores = os.cpu_count() or 1
    if cores < 2:
        pytest.skip("needs two cores")
    # Control: hashlib releases the GIL too; if two of its hashes do not overlap either, this
    # (shared) machine has no second core free right now, and the timing says nothing.
    data = b"x" * (32 << 20)
    control = pair_ratio(lambda: hashlib.sha256(data).digest())
    if control > 1.6:
        pytest.skip(f"two GIL-free hashlib calls took {control:.2f}x one: no free core to overlap on "
                    "(the GIL test above still ran)")
    options = dict(mode="das", size=(256, 256), threads=1, step=0.25)
    ratio = pair_ratio(lambda: dasray.render(head, **options), tries=5)
    # Serialised by the GIL the pair would take 2x; overlapped it takes ~1x on two free cores.
    assert ratio < 1.6, f"two renders took {ratio:.2f}x one render's wall time (hashlib: {control:.2f}x)"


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
