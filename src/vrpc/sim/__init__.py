"""vrpc.sim."""
