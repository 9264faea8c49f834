# Tests of apps/ (added with the module).
