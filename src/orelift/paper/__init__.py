"""Reproduction of the paper's section 2: studies S1-S3, the collision boundary, the published
statements (docs/paper.md), figures 6-21 and an HTML report (``orelift paper``)."""
