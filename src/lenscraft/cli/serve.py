"""``lenscraft serve``: the local HTTP service and the studio (DESIGN.md §7)."""

from __future__ import annotations

import signal
import socket

import typer

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def register(app: typer.Typer) -> None:
    @app.command()
    def serve(
        host: str = typer.Option("127.0.0.1", "--host",
                                 help="Address to bind (loopback by default; 0.0.0.0 = every interface)."),
        port: int = typer.Option(8765, "--port", min=1, max=65535, help="TCP port."),
        workers: int = typer.Option(1, "--workers", min=1, max=64,
                                    help="Server processes (each loads its own models); more than "
                                         "one uses more cores for many clients at once."),
        log_level: str = typer.Option("warning", "--log-level",
                                      help="uvicorn's log level: critical, error, warning, info, debug."),
    ) -> None:
        """Serve LensCraft over HTTP: /shoot, /translate, /inspect, /export, /health, the
        studio at / and the API docs at /docs. Ctrl-C or SIGTERM stops it."""
        import uvicorn

        from lenscraft.errors import InputError, LensCraftError

        if log_level not in ("critical", "error", "warning", "info", "debug", "trace"):
            raise InputError(f"--log-level: expected critical, error, warning, info or debug, got {log_level!r}")
        if host not in LOOPBACK:
            typer.echo(f"warning: --host {host} serves LensCraft to other machines on the network; "
                       "it has no authentication. Use 127.0.0.1 unless you mean it.", err=True)
        try:  # a clear message for a taken port or a bad address, before uvicorn starts
            socket.create_server((host, port), family=socket.AF_INET6 if ":" in host else socket.AF_INET).close()
        except OSError as err:
            raise LensCraftError(f"could not serve on {host}:{port}: {err.strerror or err}") from None
        # uvicorn catches SIGINT and SIGTERM itself (stops accepting, finishes the requests in
        # flight) and re-raises the signal once done: these no-op handlers take that re-raise,
        # so a signalled stop is a clean exit 0.
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda *_: None)
        shown = f"[{host}]" if ":" in host else host
        typer.echo(f"lenscraft serve: http://{shown}:{port}/ (the studio; API docs at /docs)"
                   + (f", {workers} worker processes" if workers > 1 else ""), err=True)
        config = uvicorn.Config("lenscraft.service.app:build_app", factory=True, host=host, port=port,
                                log_level=log_level, timeout_graceful_shutdown=5, access_log=False,
                                workers=workers)
        if workers > 1:
            from uvicorn.supervisors import Multiprocess

            Multiprocess(config, sockets=[config.bind_socket()]).run()
            typer.echo("lenscraft serve: stopped", err=True)
            return
        server = uvicorn.Server(config)
        server.run()
        if not server.started:
            raise LensCraftError(f"could not serve on {host}:{port} (is the port taken?)")
        typer.echo("lenscraft serve: stopped", err=True)
