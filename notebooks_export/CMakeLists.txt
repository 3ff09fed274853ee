# notebooks_export/: export_notebook.py writes and executes a results
# directory's notebook with Debian's python3 and jupyter-nbconvert (see
# README.md). Nothing to compile; `ctcr-suction notebook DIR` calls it and
# tests/experiments runs it on a small results directory.
