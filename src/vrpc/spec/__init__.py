"""vrpc.spec."""
