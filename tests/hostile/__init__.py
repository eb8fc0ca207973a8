"""Hostile inputs and faults: every bad input refused in time, nothing of the user lost."""
