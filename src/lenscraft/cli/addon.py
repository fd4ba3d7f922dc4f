"""``lenscraft addon blender --out lenscraft_blender.zip``: add-ons for other tools."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    addon = typer.Typer(help="Write LensCraft's add-ons for other tools.", no_args_is_help=True)

    @addon.command("blender")
    def blender(
        out: Path = typer.Option(Path("lenscraft_blender.zip"), "--out", "-o",
                                 help="The add-on zip to write (install it in Blender 4.2+: "
                                      "Preferences > Add-ons > Install from Disk)."),
    ) -> None:
        """Write the Blender add-on: import trajectories as animated cameras, or film shots
        with a running `lenscraft serve` from the 3D view's sidebar (N)."""
        from lenscraft.addon import build_blender_zip

        typer.echo(str(build_blender_zip(out)))

    app.add_typer(addon, name="addon")
