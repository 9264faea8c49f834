# Tests of lbm/ (added with the module).
