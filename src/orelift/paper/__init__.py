"""Reproduction of the paper's section 2: studies S1-S3, the collision boundary, the published
statements of MODEL.md section 7, figures 6-21 and an HTML report (``orelift paper``)."""
