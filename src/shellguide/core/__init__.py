"""Foundations every layer may use: errors, number checks, guards, diagnostics, files."""
