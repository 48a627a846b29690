"""The tour guide as a separate program: GoTo/Resume over a local socket.

The thesis' tour guide and navigation were two programs joined by a polled file; here they are
joined by JSON-RPC 2.0 over a Unix domain socket, one object per line (``docs/guide-protocol.md``).

- :mod:`~robias_console.guide.protocol`: framing, requests, parameters, responses (pure);
- :mod:`~robias_console.guide.endpoint`: the socket's path, its private directory, stale and
  live sockets;
- :mod:`~robias_console.guide.service`: the methods on a live session (busy, waiting calls,
  subscribers);
- :mod:`~robias_console.guide.server`: connections on an asyncio loop;
- :mod:`~robias_console.guide.headless`: ``robias serve``'s pacing of the session;
- :mod:`~robias_console.guide.console`: the same server inside the Textual console;
- :mod:`~robias_console.guide.client`: a blocking client for scripts and ``robias guide``;
- :mod:`~robias_console.guide.tour`: the thesis' tour guide, played over a client.
"""
