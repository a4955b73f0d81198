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

A message is JSON ``{"id": execution_id, "events": [...]}``: the events the
sender has just committed, as the stream sends them
(:func:`services.jobs.store.event_json`), or none (then the stream reads
them). A stream sends pushed events only when they continue its numbering
exactly (``seq`` = the last one sent + 1, without a gap); anything else (a
gap, a lost or reordered message, a resumed stream) is read from the
database, so the stream is the same as if it had read every event there,
one hop sooner.
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import json
import logging
import secrets
import socket
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

log = logging.getLogger("services.jobs")

#: Redis pub/sub channel of the notifications.
CHANNEL = "vsl-sp:execution-events"

#: Longest a waiting stream goes without reading the database, seconds (the
#: notifications are an accelerator, never the only way news arrives).
FALLBACK_POLL_S = 0.5

#: Longest pause between two attempts to subscribe to Redis, seconds.
MAX_RESUBSCRIBE_S = 5.0

#: Largest datagram sent with its events (loopback takes 64 KiB); larger: the id only.
MAX_DATAGRAM = 60_000

#: Pushed events a waiter keeps before it forgets them (and reads the database instead).
MAX_PUSHED = 1000

Events = Sequence[Mapping[str, Any]]


def encode(execution_id: str, events: Events = (), key: str = "") -> bytes:
    """A notification as sent: JSON ``{"id", "events"}`` (and ``"key"`` over UDP)."""
    body: dict[str, Any] = {"id": execution_id, "events": list(events)}
    if key:
        body["key"] = key
    return json.dumps(body, separators=(",", ":")).encode()


def decode(message: bytes | str, key: str = "") -> tuple[str, list[dict[str, Any]]]:
    """``(execution_id, events)`` of a notification; ``("", [])`` for anything else,
    or when it does not carry ``key`` (a datagram from another local process)."""
    try:
        body = json.loads(message)
        if key and not hmac.compare_digest(str(body.get("key", "")), key):
            return "", []
        events = [
            e
            for e in body.get("events", [])
            if isinstance(e, dict) and isinstance(e.get("seq"), int)
        ]
        return str(body["id"]), events
    except (ValueError, TypeError, KeyError, AttributeError):
        return "", []


class Notifier(Protocol):
    """What a worker (or the API) calls after committing events of an execution."""

    def notify(self, execution_id: str, events: Events = ()) -> None:
        """Say that ``execution_id`` has news, the committed ``events`` if given
        (never raises, never blocks for long)."""

    def close(self) -> None:
        """Release the connection."""


class NullNotifier:
    """No one to tell (the waiters poll at :data:`FALLBACK_POLL_S`)."""

    def notify(self, execution_id: str, events: Events = ()) -> None:
        return None

    def close(self) -> None:
        return None


#: Where embedded workers send their datagrams: host, port, and the key that proves
#: a datagram comes from a worker the API process started (not any local process).
UdpAddress = tuple[str, int, str]


class UdpNotifier:
    """A datagram per notification to the API process's :class:`EventHub` on loopback."""

    def __init__(self, address: UdpAddress) -> None:
        host, port, self.key = address
        self.address = (host, port)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setblocking(False)

    def notify(self, execution_id: str, events: Events = ()) -> None:
        message = encode(execution_id, events, self.key)
        if len(message) > MAX_DATAGRAM:
            message = encode(execution_id, (), self.key)
        with contextlib.suppress(OSError):  # full buffer, API gone: the waiters poll
            self._sock.sendto(message, self.address)

    def close(self) -> None:
        self._sock.close()


class RedisNotifier:
    """``PUBLISH`` on :data:`CHANNEL` of the broker's Redis."""

    def __init__(self, url: str) -> None:
        from redis import Redis

        self._redis = Redis.from_url(url, socket_connect_timeout=1, socket_timeout=1)

    def notify(self, execution_id: str, events: Events = ()) -> None:
        from redis.exceptions import RedisError

        try:
            self._redis.publish(CHANNEL, encode(execution_id, events))
        except RedisError:  # the broker is away: the waiters poll
            log.debug("notification of %s not published", execution_id, exc_info=True)

    def close(self) -> None:
        self._redis.close()


def make_notifier(broker_url: str | None, address: UdpAddress | None) -> Notifier:
    """The worker-side notifier: Redis with a broker, UDP to ``address`` without."""
    if broker_url:
        return RedisNotifier(broker_url)
    if address is not None:
        return UdpNotifier(address)
    return NullNotifier()


class _Datagrams(asyncio.DatagramProtocol):
    def __init__(self, wake: Callable[[str, Events], None], key: str) -> None:
        self.wake, self.key = wake, key

    def datagram_received(self, data: bytes, addr: Any) -> None:
        execution_id, events = decode(data, self.key)
        if execution_id:
            self.wake(execution_id, events)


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
        self.address: UdpAddress | None = None
        self._key = secrets.token_hex(16)
        self._waiters: dict[str, set[_Waiter]] = {}
        self._transport: asyncio.DatagramTransport | None = None
        self._task: asyncio.Task[None] | None = None
        self._publisher: Notifier = NullNotifier()
        self._loop: asyncio.AbstractEventLoop | None = None
        self.received = 0

    # -- the loop's side ------------------------------------------------------------
    def wake(self, execution_id: str, events: Events = ()) -> None:
        """Wake every waiter of ``execution_id``, handing it ``events`` (on the event loop)."""
        self.received += 1
        for waiter in self._waiters.get(execution_id, ()):
            waiter.push(events)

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
            lambda: _Datagrams(self.wake, self._key), local_addr=("127.0.0.1", 0)
        )
        self._transport = transport
        host, port = transport.get_extra_info("sockname")[:2]
        self.address = (str(host), int(port), self._key)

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
                            self.wake(*decode(message["data"]))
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
        self._pushed: list[dict[str, Any]] = []

    def __enter__(self) -> _Waiter:
        self.hub._waiters.setdefault(self.execution_id, set()).add(self)
        return self

    def __exit__(self, *exc: object) -> None:
        waiters = self.hub._waiters.get(self.execution_id)
        if waiters is not None:
            waiters.discard(self)
            if not waiters:
                del self.hub._waiters[self.execution_id]

    def push(self, events: Events) -> None:
        """News: keep ``events`` (up to :data:`MAX_PUSHED`) and wake the wait."""
        if len(self._pushed) + len(events) > MAX_PUSHED:
            self._pushed.clear()  # too many unread: the database has them all
        else:
            self._pushed.extend(dict(e) for e in events)
        self.event.set()

    def clear(self) -> None:
        """Forget the news seen so far (call before reading the database)."""
        self.event.clear()

    def take(self, after: int) -> list[dict[str, Any]] | None:
        """The pushed events that continue a stream at ``after`` (None: read the database).

        Events numbered at most ``after`` (sent already) are dropped; the rest
        are returned only if they run ``after + 1, after + 2, ...`` without a gap.
        """
        pushed = sorted(
            {int(e["seq"]): e for e in self._pushed if int(e.get("seq", 0)) > after}.items()
        )
        self._pushed.clear()
        if not pushed:
            return None
        if [seq for seq, _ in pushed] != list(range(after + 1, after + 1 + len(pushed))):
            return None
        return [e for _, e in pushed]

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
    "UdpAddress",
    "UdpNotifier",
    "decode",
    "encode",
    "make_notifier",
]
