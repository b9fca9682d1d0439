"""Adapters between files and core types."""
