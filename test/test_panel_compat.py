"""viser's message buffer, woken from another thread as the panel's ROS thread wakes it."""

import asyncio
import threading

from dh_robot_sim.panel.compat import LoopSafeEvent, make_message_buffers_loop_safe
from viser.infra._async_message_buffer import AsyncMessageBuffer


def run_loop():
    """Return (an event loop running on a thread of its own, a stop for it)."""
    loop = asyncio.new_event_loop()
    thread = threading.Thread(target=loop.run_forever, daemon=True)
    thread.start()

    def stop():
        loop.call_soon_threadsafe(loop.stop)
        thread.join(5.0)
        loop.close()
    return loop, stop


def test_a_set_from_another_thread_is_left_to_the_loop_and_wakes_the_waiter():
    loop, stop = run_loop()
    try:
        event = LoopSafeEvent(loop)
        woken = asyncio.run_coroutine_threadsafe(asyncio.wait_for(event.wait(), 5.0), loop)
        event.set()  # this thread: ignored, the waiters untouched
        assert not event.is_set()
        loop.call_soon_threadsafe(event.set)  # as viser's push does next
        assert woken.result(5.0) is True and event.is_set()
    finally:
        stop()


def test_pushes_from_another_thread_while_the_loop_waits_never_break_the_buffer():
    assert make_message_buffers_loop_safe()
    assert make_message_buffers_loop_safe()  # once is enough: a second call changes nothing
    loop, stop = run_loop()
    try:
        buffer = AsyncMessageBuffer(loop, persistent_messages=True)
        assert isinstance(buffer.message_event, LoopSafeEvent)
        wakes = []

        async def consume(rounds):  # viser's window generator: wait, clear, again
            for _ in range(rounds):
                try:
                    await asyncio.wait_for(buffer.message_event.wait(), 0.001)
                    wakes.append(1)
                except asyncio.TimeoutError:
                    pass
                buffer.message_event.clear()
        consuming = asyncio.run_coroutine_threadsafe(consume(3000), loop)
        errors = []
        while not consuming.done():
            try:
                buffer.message_event.set()  # what push() does on the calling thread
                loop.call_soon_threadsafe(buffer.message_event.set)
            except RuntimeError as error:
                errors.append(error)
        consuming.result(5.0)
        assert errors == [] and wakes  # the loop's own sets wake it
    finally:
        stop()
