"""Subjects: classes and size priors, boxes, motions."""
