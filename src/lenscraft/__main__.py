from lenscraft.cli import run

run()
