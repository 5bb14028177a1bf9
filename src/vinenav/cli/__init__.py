"""The ``vinenav`` command line: a thin layer over library functions (STYLE.md §12)."""
