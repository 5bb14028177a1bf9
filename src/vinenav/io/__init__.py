"""I/O: validated YAML configuration; recording comes later."""
