"""Pictures of a trajectory: the storyboard PNG (``render_storyboard``) that ``lenscraft
shoot`` writes as ``preview.png``, and the words about a shot shared with the viewer."""

from lenscraft.preview.storyboard import render_storyboard, sample_frames

__all__ = ["render_storyboard", "sample_frames"]
