"""Subjects: classes and size priors, boxes, motions, and ``SubjectBatch`` (B subjects
over T frames as arrays)."""

from lenscraft.subject.batch import (
    CLASS_NAMES,
    SubjectBatch,
    sample_subjects,
    track_from_spec,
)
from lenscraft.subject.classes import SUBJECT_CLASSES, SubjectClass, subject_class
from lenscraft.subject.motion import motion_tracks

__all__ = [
    "CLASS_NAMES", "SUBJECT_CLASSES", "SubjectBatch", "SubjectClass", "motion_tracks",
    "sample_subjects", "subject_class", "track_from_spec",
]
