"""``.tlog`` writing and reading, and replaying a tlog into a rerun recording."""
