"""The compiler (SCD -> low-level instruction) and the batched simulator (instruction +
subject -> camera trajectory). Interface (S) of CONTRACTS.md."""

from lenscraft.simulate.compiler import (
    DEFAULTS,
    MOVE_RULES,
    REJECT_REASONS,
    CompiledBatch,
    compile_codes,
    compile_shot,
    shot_codes,
)
from lenscraft.simulate.instruction_batch import HIGH_KEYS, InstructionBatch
from lenscraft.simulate.simulator import CameraBatch, simulate

__all__ = [
    "DEFAULTS",
    "HIGH_KEYS",
    "MOVE_RULES",
    "REJECT_REASONS",
    "CameraBatch",
    "CompiledBatch",
    "InstructionBatch",
    "compile_codes",
    "compile_shot",
    "shot_codes",
    "simulate",
]
