# The softsand command line program.
