"""Scenario files: schema, hand inputs, dotted overrides, the physics block."""
