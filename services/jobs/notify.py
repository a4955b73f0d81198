"""Wake-ups of event streams when an execution's events are stored.

The database stays the only source of truth: a stream reads its events from
``execution_events`` (so resuming with ``Last-Event-ID`` works as before). A
notification only says "execution X has news, read now", so a stream that
waits for one costs nothing between events and reads within a few
milliseconds of the commit instead of on its next poll. Notifications may be
lost (a restart, a dropped datagram, a broker away): every waiter also reads
again after :data:`FALLBACK_POLL_S` seconds without one.

Transports, by deployment:

* with a broker (``VSL_SP_BROKER_URL``): Redis pub/sub on :data:`CHANNEL`;
  every ``vsl-sp worker`` publishes, every API process subscribes
  (:class:`RedisNotifier`, :class:`EventHub` with ``redis_url``);
* embedded workers (no broker): a UDP datagram to the API process that
  started them, on loopback (:class:`UdpNotifier`; the port is handed to the
  pool's initializer). UDP never blocks the worker and a worker killed in the
  middle of a send leaves no lock held, unlike a pipe or a queue shared by
  the pool's processes.

A message is the execution id (32 hex characters), nothing else.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
from collections.abc import Callable
from typing import Any, Protocol

log = logging.getLogger("services.jobs")

#: Redis pub/sub channel of the notifications.
CHANNEL = "vsl-sp:execution-events"

#: Longest a waiting stream goes without reading the database, seconds (the
#: notifications are an accelerator, never the only way news arrives).
FALLBACK_POLL_S = 0.5

#: Longest pause between two attempts to subscribe to Redis, seconds.
MAX_RESUBSCRIBE_S = 5.0


class Notifier(Protocol):
    """What a worker (or the API) calls after committing events of an execution."""

    def notify(self, execution_id: str) -> None:
        """Say that ``execution_id`` has news (never raises, never blocks for long)."""

    def close(self) -> None:
        """Release the connection."""


class NullNotifier:
    """No one to tell (the waiters poll at :data:`FALLBACK_POLL_S`)."""

    def notify(self, execution_id: str) -> None:
        return None

    def close(self) -> None:
        return None


class UdpNotifier:
    """A datagram per notification to the API process's :class:`EventHub` on loopback."""

    def __init__(self, address: tuple[str, int]) -> None:
        self.address = address
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setblocking(False)

    def notify(self, execution_id: str) -> None:
        with contextlib.suppress(OSError):  # full buffer, API gone: the waiters poll
            self._sock.sendto(execution_id.encode("ascii", "replace"), self.address)

    def close(self) -> None:
        self._sock.close()


class RedisNotifier:
    """``PUBLISH`` on :data:`CHANNEL` of the broker's Redis."""

    def __init__(self, url: str) -> None:
        from redis import Redis

        self._redis = Redis.from_url(url, socket_connect_timeout=1, socket_timeout=1)

    def notify(self, execution_id: str) -> None:
        from redis.exceptions import RedisError

        try:
            self._redis.publish(CHANNEL, execution_id)
        except RedisError:  # the broker is away: the waiters poll
            log.debug("notification of %s not published", execution_id, exc_info=True)

    def close(self) -> None:
        self._redis.close()


def make_notifier(broker_url: str | None, address: tuple[str, int] | None) -> Notifier:
    """The worker-side notifier: Redis with a broker, UDP to ``address`` without."""
    if broker_url:
        return RedisNotifier(broker_url)
    if address is not None:
        return UdpNotifier(address)
    return NullNotifier()


class _Datagrams(asyncio.DatagramProtocol):
    def __init__(self, wake: Callable[[str], None]) -> None:
        self.wake = wake

    def datagram_received(self, data: bytes, addr: Any) -> None:
        self.wake(data.decode("ascii", "replace"))


class EventHub:
    """The API process's end: waiters per execution, woken by the notifications.

    Everything runs on the event loop (no thread): the UDP endpoint is an
    asyncio datagram endpoint, the Redis subscription a ``redis.asyncio`` task.

    Parameters
    ----------
    redis_url
        Subscribe to :data:`CHANNEL` there (the broker); ``None``: listen for
        datagrams on ``127.0.0.1`` (:attr:`address`, for embedded workers).
    """

    def __init__(self, redis_url: str | None = None) -> None:
        self.redis_url = redis_url
        self.address: tuple[str, int] | None = None
        self._waiters: dict[str, set[asyncio.Event]] = {}
        self._transport: asyncio.DatagramTransport | None = None
        self._task: asyncio.Task[None] | None = None
        self._publisher: Notifier = NullNotifier()
        self._loop: asyncio.AbstractEventLoop | None = None
        self.received = 0

    # -- the loop's side ------------------------------------------------------------
    def wake(self, execution_id: str) -> None:
        """Wake every waiter of ``execution_id`` (on the event loop)."""
        self.received += 1
        for event in self._waiters.get(execution_id, ()):
            event.set()

    def waiter(self, execution_id: str) -> _Waiter:
        """A waiter for ``execution_id``'s news (``with hub.waiter(id) as w: await w.wait()``)."""
        return _Waiter(self, execution_id)

    def publish(self, execution_id: str) -> None:
        """News of ``execution_id`` stored by this process (a cancel, a failed job).

        Through Redis with a broker, so every API process hears it; else to this
        hub's waiters. Call it from a worker thread (``run_in_threadpool``,
        ``asyncio.to_thread``), not on the event loop: publishing may block.
        """
        if self.redis_url:
            self._publisher.notify(execution_id)
        elif self._loop is not None:
            with contextlib.suppress(RuntimeError):  # the loop has closed
                self._loop.call_soon_threadsafe(self.wake, execution_id)

    async def start(self) -> None:
        """Listen (UDP endpoint or Redis subscription) in the running loop."""
        loop = self._loop = asyncio.get_running_loop()
        if self.redis_url:
            self._publisher = RedisNotifier(self.redis_url)
            self._task = loop.create_task(self._subscribe())
            return
        transport, _ = await loop.create_datagram_endpoint(
            lambda: _Datagrams(self.wake), local_addr=("127.0.0.1", 0)
        )
        self._transport = transport
        host, port = transport.get_extra_info("sockname")[:2]
        self.address = (str(host), int(port))

    async def _subscribe(self) -> None:
        from redis.asyncio import Redis
        from redis.exceptions import RedisError

        assert self.redis_url is not None
        pause = 0.5
        while True:
            client = Redis.from_url(self.redis_url, socket_connect_timeout=2)
            try:
                async with client.pubsub() as pubsub:
                    await pubsub.subscribe(CHANNEL)
                    pause = 0.5
                    async for message in pubsub.listen():
                        if message.get("type") == "message":
                            data = message["data"]
                            self.wake(data.decode() if isinstance(data, bytes) else str(data))
            except (RedisError, OSError) as exc:
                log.warning("event notifications: Redis away (%s); streams poll meanwhile", exc)
            finally:
                with contextlib.suppress(Exception):
                    await client.aclose()
            await asyncio.sleep(pause)
            pause = min(2 * pause, MAX_RESUBSCRIBE_S)

    async def stop(self) -> None:
        """Stop listening."""
        if self._transport is not None:
            self._transport.close()
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
        self._publisher.close()


class _Waiter:
    """One stream's (or wait's) registration with the hub for one execution."""

    def __init__(self, hub: EventHub, execution_id: str) -> None:
        self.hub, self.execution_id = hub, execution_id
        self.event = asyncio.Event()

    def __enter__(self) -> _Waiter:
        self.hub._waiters.setdefault(self.execution_id, set()).add(self.event)
        return self

    def __exit__(self, *exc: object) -> None:
        waiters = self.hub._waiters.get(self.execution_id)
        if waiters is not None:
            waiters.discard(self.event)
            if not waiters:
                del self.hub._waiters[self.execution_id]

    def clear(self) -> None:
        """Forget the news seen so far (call before reading the database)."""
        self.event.clear()

    async def wait(self, timeout_s: float = FALLBACK_POLL_S) -> bool:
        """Until news arrives (True) or ``timeout_s`` passed (False)."""
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(self.event.wait(), timeout_s)
            return True
        return False


__all__ = [
    "CHANNEL",
    "FALLBACK_POLL_S",
    "EventHub",
    "Notifier",
    "NullNotifier",
    "RedisNotifier",
    "UdpNotifier",
    "make_notifier",
]
