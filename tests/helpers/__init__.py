"""Helpers and fixtures the test files share (no test file imports another)."""
