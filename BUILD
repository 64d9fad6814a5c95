# carnet-bench: see README.md for the layout.
