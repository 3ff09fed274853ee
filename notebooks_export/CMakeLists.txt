# notebooks_export/: notebook writer (see README.md)
