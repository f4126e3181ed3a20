"""Files: atomic writes, the run directory's store (the writer) and a finished run (the reader)."""
