"""vrpc.world."""
