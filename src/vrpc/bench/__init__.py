"""vrpc.bench."""
