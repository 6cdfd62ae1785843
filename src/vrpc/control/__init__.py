"""vrpc.control."""
