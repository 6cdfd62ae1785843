"""vrpc.plan."""
