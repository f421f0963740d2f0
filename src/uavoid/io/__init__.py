"""Readers and writers of files at the edges: DAIDALUS encounters (:mod:`uavoid.io.daa`)."""
