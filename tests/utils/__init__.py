"""Helpers shared by the test rooms: real processes on free ports, factories."""
