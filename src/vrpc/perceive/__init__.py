"""vrpc.perceive."""
