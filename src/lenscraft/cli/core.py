"""Commands about the language itself: ``lenscraft schema``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def schema(
        kind: str = typer.Option("spec", help="'shot' (an SCD) or 'spec' (SCD + subject, frames, fps)."),
        out: Optional[Path] = typer.Option(None, "--out", help="Write to FILE instead of stdout."),
    ) -> None:
        """Print the JSON Schema of a shot description or a spec file."""
        from lenscraft.errors import InputError
        from lenscraft.language.schema import json_schema
        from lenscraft.trajectory import write_text_atomic

        if kind not in ("shot", "spec"):
            raise InputError(f"--kind: expected 'shot' or 'spec', got {kind!r}")
        text = json.dumps(json_schema(kind), indent=2)
        if out is None:
            typer.echo(text)
        else:
            write_text_atomic(out, text + "\n")
