"""Sweeps over runs: benchmark, stability envelope, validation against theory, gallery."""
