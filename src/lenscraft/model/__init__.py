"""The LensCraft network (paper §3): config, representation, discrepancy, network, losses,
schedules, checkpoints, and the generation pipeline (``lenscraft.model.pipeline.generate``)."""
