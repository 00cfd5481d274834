"""
viser called from the panel's ROS thread: its message buffer's wake-up made loop-safe.

viser lets any thread set a GUI or scene property: the message is queued under a lock, and
the buffer's asyncio.Event is set twice, once from the calling thread and once through
``call_soon_threadsafe``. An asyncio.Event is not thread-safe: set from the ROS thread while
viser's loop adds or removes a waiter, it raised "deque mutated during iteration" and ended
the panel (seen once in CI, viser 1.1.1). Here the buffer's event ignores a set() from
any thread but its loop's, where the second call sets it; nothing reads it in between.
"""

import asyncio


class LoopSafeEvent(asyncio.Event):
    """An asyncio.Event of ``loop`` whose set() counts only when called on that loop."""

    def __init__(self, loop):
        super().__init__()
        self._owner = loop

    def set(self):  # noqa: A003 - asyncio.Event.set, overridden
        """Set the event, on its loop's thread; elsewhere do nothing (see the module)."""
        try:
            running = asyncio.get_running_loop()
        except RuntimeError:  # no loop runs in this thread
            return
        if running is self._owner:
            super().set()


def make_message_buffers_loop_safe():
    """
    Give every viser message buffer made from now on a LoopSafeEvent; return whether done.

    False when viser's buffer is not the one this was written for (the patch is skipped).
    """
    try:
        from viser.infra._async_message_buffer import AsyncMessageBuffer
    except ImportError:
        return False
    made = AsyncMessageBuffer.__init__
    if getattr(made, 'loop_safe', False):
        return True
    if 'message_event' not in getattr(AsyncMessageBuffer, '__dataclass_fields__', {}):
        return False

    def loop_safe_init(self, *args, **kwargs):
        made(self, *args, **kwargs)
        self.message_event = LoopSafeEvent(self.event_loop)
    loop_safe_init.loop_safe = True
    AsyncMessageBuffer.__init__ = loop_safe_init
    return True


def viser_server(host, port):
    """Return a viser.ViserServer on ``host``:``port`` whose buffers are loop-safe."""
    import viser
    make_message_buffers_loop_safe()
    return viser.ViserServer(host=host, port=port, verbose=False)


__all__ = ['LoopSafeEvent', 'make_message_buffers_loop_safe', 'viser_server']
