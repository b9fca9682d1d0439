"""Controllers and behaviours: pure state machines from observations to velocity commands."""
