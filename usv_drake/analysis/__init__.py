"""Reading a finished run: its metrics, how they read in tables and CSV, its figures."""
