"""vrpc.mission."""
