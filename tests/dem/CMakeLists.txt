# Tests of dem/ (added with the module).
