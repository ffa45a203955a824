"""Motion profiles every room may use (the lowest room: numpy only)."""
