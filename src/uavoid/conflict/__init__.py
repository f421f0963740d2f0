"""Conflict prediction: straight-flight CPA, DO-365 quantities and turning intruders."""
