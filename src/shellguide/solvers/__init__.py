"""Solvers: the paper's closed-form strategies, the limiter, and the whole-body QP."""
