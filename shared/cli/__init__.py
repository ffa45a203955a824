"""What every command line uses: one-line parse errors, number types, file checks, and the
error boundary that maps any failure to an exit code (see docs/notes/cli.md)."""
